//! The failure-loop escape: what breaks a loop in which a robot pinned at a wall or a doorway
//! jamb fails on nearly every step (each recovery passes after one back-off, so the recovery's
//! move limit never trips).
//!
//! After the normal recovery of a policy failure, if the [`EscapeConfig::failures`] most recent
//! failures happened within [`EscapeConfig::within_m`] metres of policy driving, the robot either
//! runs a scripted manoeuvre (the failure history is cleared) or, when this is the
//! [`EscapeConfig::resets_after`]-th escape within that distance, is placed at a seeded random
//! free pose (both histories are cleared). The manoeuvre ([`crate::Env::recover`] runs it):
//! 1. *Scan*: [`EscapeConfig::scan_turns`] times, record the smallest front reading (the
//!    recovery's front sonars, [`crate::recovery::FRONT_SECTOR_DEG`]), then turn in place by
//!    `360° / scan_turns` (to the left).
//! 2. *Turn* in place to the recorded heading with the largest value (the first of equals), the
//!    short way, in moves of the scan angle.
//! 3. *Drive* forward in moves of [`EscapeConfig::drive_move_m`], at most
//!    [`EscapeConfig::drive_moves`], while the smallest front reading is at least
//!    [`EscapeConfig::drive_clearance_m`].
//! 4. A move that fails (bumper or danger zone) is an escape failure: it is recovered by the
//!    normal rules and ends the manoeuvre. A manoeuvre that ends without one runs the normal
//!    rules too if its end pose is not in the safe zone, so a recovery always ends safe (or with
//!    a random free pose).
//!
//! Failures during a manoeuvre do not enter the failure history. Any placement of the robot
//! (a reset, an external or escape reset, `set_pose`) clears both histories.

use std::collections::VecDeque;

use serde::{Deserialize, Serialize};

use crate::error::{Lower, Result, check_clearance, check_count, check_within};

/// Largest accepted `escape.failures` (K) and `escape.resets_after`.
pub const MAX_ESCAPE_COUNT: usize = 1000;

/// Largest accepted `escape.within_m` (D), metres of policy driving.
pub const MAX_ESCAPE_WITHIN_M: f64 = 1000.0;

/// Most headings one scan may take (`escape.scan_turns`).
pub const MAX_SCAN_TURNS: usize = 360;

/// Most forward moves one manoeuvre may take (`escape.drive_moves`).
pub const MAX_DRIVE_MOVES: usize = 10_000;

/// Largest accepted `escape.drive_move_m` (one forward move of the manoeuvre), metres.
pub const MAX_DRIVE_MOVE_M: f64 = 1.0;

/// The failure-loop escape's settings (the `[env.escape]` table); `Default` gives the rule the
/// wander lab measured (K = 3 failures within D = 1.0 m, a reset at the 3rd escape within 1.0 m,
/// a 12 × 30° scan, up to ten 0.10 m moves while the front keeps 0.6 m).
///
/// In TOML (every key optional):
/// ```toml
/// [escape]
/// enabled = true
/// failures = 3
/// within_m = 1.0
/// resets_after = 3
/// scan_turns = 12
/// drive_moves = 10
/// drive_move_m = 0.10
/// drive_clearance_m = 0.6
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EscapeConfig {
    /// Whether the rule runs at all. Default false (the paper's simulator has no such rule).
    pub enabled: bool,
    /// K: this many failures within `within_m` of policy driving start an escape. Default 3.
    pub failures: usize,
    /// D: metres of policy driving (recovery and escape moves excluded) that K failures, or
    /// `resets_after` escapes, must fall within. Default 1.0.
    pub within_m: f64,
    /// The escape that makes this many within `within_m` places the robot at a random free
    /// pose instead of running the manoeuvre. Default 3.
    pub resets_after: usize,
    /// Headings scanned, evenly over a full turn (`360 / scan_turns` degrees apart). Default 12.
    pub scan_turns: usize,
    /// Most forward moves after the scan. Default 10.
    pub drive_moves: usize,
    /// Length of one forward move, metres. Default 0.10.
    pub drive_move_m: f64,
    /// A forward move needs every front reading at or above this many metres. Default 0.6.
    pub drive_clearance_m: f64,
}

impl Default for EscapeConfig {
    fn default() -> Self {
        Self {
            enabled: false,
            failures: 3,
            within_m: 1.0,
            resets_after: 3,
            scan_turns: 12,
            drive_moves: 10,
            drive_move_m: 0.10,
            drive_clearance_m: 0.6,
        }
    }
}

impl EscapeConfig {
    /// The scan's turn between headings, radians.
    pub fn scan_turn_rad(&self) -> f64 {
        std::f64::consts::TAU / self.scan_turns as f64
    }

    /// Checks every field (also when disabled), naming the first bad one as `escape.<field>`,
    /// its value and the limit; `max_range_m` is the sonar's range (`drive_clearance_m` must be
    /// under it).
    pub fn validate(&self, max_range_m: f64) -> Result<()> {
        check_count("escape.failures", self.failures, 1, MAX_ESCAPE_COUNT)?;
        check_within("escape.within_m", self.within_m, (0.0, Lower::Open), MAX_ESCAPE_WITHIN_M)?;
        check_count("escape.resets_after", self.resets_after, 1, MAX_ESCAPE_COUNT)?;
        check_count("escape.scan_turns", self.scan_turns, 2, MAX_SCAN_TURNS)?;
        check_count("escape.drive_moves", self.drive_moves, 0, MAX_DRIVE_MOVES)?;
        check_within("escape.drive_move_m", self.drive_move_m, (0.0, Lower::Open), MAX_DRIVE_MOVE_M)?;
        check_clearance("escape.drive_clearance_m", self.drive_clearance_m, max_range_m, max_range_m)
    }
}

/// What the rule decided after a failure's recovery.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Escape {
    /// Run the manoeuvre.
    Manoeuvre,
    /// Place the robot at a random free pose.
    Reset,
}

/// The policy distance (metres driven so far) at recent failures and escapes.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub(crate) struct EscapeMemory {
    failures: VecDeque<f64>,
    escapes: VecDeque<f64>,
}

impl EscapeMemory {
    /// Records a failure that happened when the policy had driven `driven_m` metres in all, and
    /// decides whether to escape.
    pub(crate) fn after_failure(&mut self, config: &EscapeConfig, driven_m: f64) -> Option<Escape> {
        self.failures.push_back(driven_m);
        while self.failures.len() > config.failures {
            self.failures.pop_front();
        }
        let oldest = *self.failures.front()?;
        if self.failures.len() < config.failures || driven_m - oldest > config.within_m {
            return None;
        }
        self.failures.clear();
        self.escapes.push_back(driven_m);
        while self.escapes.front().is_some_and(|&e| driven_m - e > config.within_m) {
            self.escapes.pop_front();
        }
        if self.escapes.len() >= config.resets_after {
            self.escapes.clear();
            Some(Escape::Reset)
        } else {
            Some(Escape::Manoeuvre)
        }
    }

    /// Forgets every failure and escape.
    pub(crate) fn clear(&mut self) {
        self.failures.clear();
        self.escapes.clear();
    }
}

/// The turn back from the end of a scan of `scan_turns` headings to heading `best` (the scan
/// started at heading 0 and turned left `scan_turns` times, a full turn): the direction
/// (`+1.0` left, `-1.0` right) and the number of scan-angle moves, the short way (left on a
/// tie).
pub(crate) fn turn_to_scanned(best: usize, scan_turns: usize) -> (f64, usize) {
    let best = best % scan_turns.max(1);
    if best <= scan_turns / 2 { (1.0, best) } else { (-1.0, scan_turns - best) }
}

/// The index of the largest of `values` (the first of equals; 0 when empty or all NaN).
pub(crate) fn most_open(values: impl IntoIterator<Item = f64>) -> usize {
    let mut best = (f64::NEG_INFINITY, 0);
    for (i, v) in values.into_iter().enumerate() {
        if v > best.0 {
            best = (v, i);
        }
    }
    best.1
}

#[cfg(test)]
mod tests {
    use super::*;

    fn on() -> EscapeConfig {
        EscapeConfig { enabled: true, ..EscapeConfig::default() }
    }

    #[test]
    fn k_failures_within_d_metres_escape_and_clear_the_failure_history() {
        let c = on();
        let mut m = EscapeMemory::default();
        assert_eq!(m.after_failure(&c, 0.0), None);
        assert_eq!(m.after_failure(&c, 0.5), None);
        assert_eq!(m.after_failure(&c, 1.0), Some(Escape::Manoeuvre), "3 failures within 1.0 m");
        assert_eq!(m.after_failure(&c, 1.0), None, "the failure history was cleared");
        assert_eq!(m.after_failure(&c, 1.0), None);
    }

    #[test]
    fn failures_spread_over_more_than_d_metres_do_not_escape() {
        let c = on();
        let mut m = EscapeMemory::default();
        for d in [0.0, 0.6, 1.2, 1.8, 2.4] {
            assert_eq!(m.after_failure(&c, d), None, "at {d} m: the oldest of 3 is 1.2 m back");
        }
        assert_eq!(m.after_failure(&c, 2.5), Some(Escape::Manoeuvre), "1.8, 2.4, 2.5");
    }

    #[test]
    fn the_third_escape_within_d_metres_is_a_reset_and_clears_both_histories() {
        let c = on();
        let mut m = EscapeMemory::default();
        let mut decisions = Vec::new();
        for _ in 0..12 {
            if let Some(e) = m.after_failure(&c, 0.3) {
                decisions.push(e);
            }
        }
        assert_eq!(
            decisions,
            [Escape::Manoeuvre, Escape::Manoeuvre, Escape::Reset, Escape::Manoeuvre],
            "escapes 1 and 2 manoeuvre, the 3rd resets, the count starts over"
        );
        // Escapes more than D apart never reset.
        let mut m = EscapeMemory::default();
        for i in 0..30 {
            let d = f64::from(i / 3) * 0.6;
            assert_ne!(m.after_failure(&c, d), Some(Escape::Reset), "at {d} m");
        }
        m.clear();
        assert_eq!(m.after_failure(&c, 100.0), None, "cleared");
    }

    #[test]
    fn the_turn_back_after_a_scan_takes_the_short_way() {
        assert_eq!(turn_to_scanned(0, 12), (1.0, 0));
        assert_eq!(turn_to_scanned(2, 12), (1.0, 2));
        assert_eq!(turn_to_scanned(6, 12), (1.0, 6), "a tie turns left");
        assert_eq!(turn_to_scanned(7, 12), (-1.0, 5));
        assert_eq!(turn_to_scanned(11, 12), (-1.0, 1));
        assert_eq!(turn_to_scanned(2, 5), (1.0, 2));
        assert_eq!(turn_to_scanned(3, 5), (-1.0, 2));
    }

    #[test]
    fn the_most_open_heading_is_the_first_largest() {
        assert_eq!(most_open([0.3, 0.9, 0.2, 0.9]), 1);
        assert_eq!(most_open([f64::NAN, 0.1]), 1);
        assert_eq!(most_open([]), 0);
    }

    #[test]
    fn bad_settings_name_the_field_and_the_limit() {
        let cases: [(EscapeConfig, &str); 8] = [
            (EscapeConfig { failures: 0, ..on() }, "escape.failures"),
            (EscapeConfig { within_m: 0.0, ..on() }, "escape.within_m"),
            (EscapeConfig { within_m: f64::NAN, ..on() }, "escape.within_m"),
            (EscapeConfig { resets_after: MAX_ESCAPE_COUNT + 1, ..on() }, "escape.resets_after"),
            (EscapeConfig { scan_turns: 1, ..on() }, "escape.scan_turns"),
            (EscapeConfig { drive_moves: MAX_DRIVE_MOVES + 1, ..on() }, "escape.drive_moves"),
            (EscapeConfig { drive_move_m: 2.0, ..on() }, "escape.drive_move_m"),
            (EscapeConfig { drive_clearance_m: 5.0, ..on() }, "escape.drive_clearance_m"),
        ];
        for (config, field) in cases {
            let err = config.validate(5.0).expect_err(field).to_string();
            assert!(err.contains(field) && err.contains("must be within"), "{field}: {err}");
        }
        assert!(on().validate(5.0).is_ok());
        assert!(EscapeConfig::default().validate(5.0).is_ok(), "the default validates");
    }
}
