//! Recovery after a failure: the paper's "very simple if-then logic" that moves the robot back
//! to the safe zone with no external restart.
//!
//! The rules look only at the sonar readings, the bumper, and whether the previous recovery
//! move was stopped by the bumper:
//! 1. *Obstacle ahead* (a front reading at or under the front clearance): if it is closer than
//!    the safe zone, back off; otherwise turn in place towards the more open side (the larger
//!    sum of readings on that side), keeping the same direction for the whole recovery so the
//!    robot never dithers in a corner. A turn the bumper stopped is followed by a back-off; a
//!    back-off the bumper stopped by a turn; if the turn was stopped too, the robot is wedged
//!    (typically diagonally in a corner): it creeps forward half a back-off while the front
//!    allows, then turns again, alternating directions.
//! 2. *Obstacle at a side* (the front is clear but a side reading is at or under the safe zone):
//!    turn half the angle away from that side (as far as the footprint allows), then drive
//!    forward one back-off distance; after a veer the bumper stopped, back off first.
//!
//! A failure in which the bumper fired first forces moves the sonars may not call for (the hit
//! can be in a blind spot between the cones): a stopped drive backs off and turns away from
//! the side of the contact (as the Pioneer's bumper segments tell it); a stopped turn turns
//! back.
//!
//! Recovery ends when every reading exceeds the safe zone and every front reading exceeds the
//! front clearance. Front sonars are those whose heading is within ±35° (for the Pioneer ring:
//! ±10° and ±30°, indices 2..=5); left ones point further left, right ones further right.

use crate::robot::Robot;

/// Sonars with |heading| up to this many degrees count as front sonars.
pub const FRONT_SECTOR_DEG: f64 = 35.0;

/// A contact closer than this (metres) to the robot's axis counts as dead ahead.
const CENTRE_CONTACT_M: f64 = 0.02;

/// What one recovery call did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub struct RecoveryOutcome {
    /// Rule moves executed (0 if the robot was already safe and nothing bumped).
    pub moves: usize,
    /// Whether the rules gave up and the robot was placed at a random free pose.
    pub external_reset: bool,
    /// Whether the failure-loop escape (`EnvConfig::escape`) ran its manoeuvre.
    pub escaped: bool,
    /// Whether the failure-loop escape placed the robot at a random free pose instead (the
    /// `escape.resets_after`-th escape within `escape.within_m` of policy driving).
    pub escape_reset: bool,
    /// Moves of the escape manoeuvre (the recovery moves after its failure are in `moves`).
    pub escape_moves: usize,
    /// Escape moves that failed (bumper or danger zone); each ends its manoeuvre.
    pub escape_failures: usize,
    /// Escape failures in which the bumper fired.
    pub escape_collisions: usize,
}

/// One recovery move.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum RecoveryMove {
    /// Drive backwards by the back-off distance.
    BackOff,
    /// Turn in place by the recovery angle; `+1.0` left, `-1.0` right.
    Turn(f64),
    /// Turn half the recovery angle (`+1.0` left, `-1.0` right), then drive forward.
    Veer(f64),
    /// Drive forward half the back-off distance (wedged in a corner: neither backing off nor
    /// turning is possible, but there is room ahead).
    Creep,
}

/// How the failure that started a recovery involved the bumper.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub(crate) enum Bump {
    /// A drive was stopped; `contact_y_m` is the contact's robot-frame lateral coordinate
    /// (positive: left), when known.
    Drive { contact_y_m: Option<f64> },
    /// A turn in place was stopped; `dir` is `+1.0` for a left turn, `-1.0` for a right one.
    Turn { dir: f64 },
}

/// A move forced by the bumper, before the reading rules apply.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Forced {
    /// A move known up front.
    Move(RecoveryMove),
    /// Turn towards the more open side, decided from the readings at that time.
    TurnOpen,
}

/// Memory carried across the moves of one recovery.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct RecoveryState {
    /// The committed turn direction for obstacles ahead.
    turn_dir: Option<f64>,
    /// The previous move and whether the bumper stopped it.
    last: Option<(RecoveryMove, bool)>,
    /// Whether the latest turn in place was stopped by the bumper.
    turn_blocked: bool,
    /// Bumper-forced moves still to run, in order.
    forced: [Option<Forced>; 2],
}

impl RecoveryState {
    /// The state at the start of a recovery after a failure with `bump`.
    pub(crate) fn after(bump: Option<Bump>) -> Self {
        let mut state = Self::default();
        match bump {
            Some(Bump::Drive { contact_y_m }) => {
                let away = match contact_y_m {
                    Some(y) if y > CENTRE_CONTACT_M => Forced::Move(RecoveryMove::Turn(-1.0)),
                    Some(y) if y < -CENTRE_CONTACT_M => Forced::Move(RecoveryMove::Turn(1.0)),
                    _ => Forced::TurnOpen,
                };
                state.forced = [Some(Forced::Move(RecoveryMove::BackOff)), Some(away)];
            }
            Some(Bump::Turn { dir }) => {
                state.forced = [Some(Forced::Move(RecoveryMove::Turn(-dir))), None];
            }
            None => {}
        }
        state
    }

    /// Whether bumper-forced moves are still pending.
    pub(crate) fn has_forced(&self) -> bool {
        self.forced.iter().any(Option::is_some)
    }

    /// Records the outcome of the move just executed.
    pub(crate) fn record(&mut self, mv: RecoveryMove, bumped: bool) {
        self.last = Some((mv, bumped));
        if let RecoveryMove::Turn(d) = mv {
            self.turn_blocked = bumped;
            self.turn_dir.get_or_insert(d);
        }
    }

    /// The committed turn direction (set to `open` if none yet), flipped first if `flip`.
    fn turn(&mut self, open: f64, flip: bool) -> RecoveryMove {
        let mut d = *self.turn_dir.get_or_insert(open);
        if flip {
            d = -d;
            self.turn_dir = Some(d);
        }
        RecoveryMove::Turn(d)
    }
}

/// The thresholds and sonar classes the rules use.
#[derive(Debug, Clone)]
pub(crate) struct RecoveryRules {
    safe_zone_m: f64,
    front_clearance_m: f64,
    creep_limit_m: f64,
    front: Vec<usize>,
    left: Vec<usize>,
    right: Vec<usize>,
    positive: Vec<usize>,
    negative: Vec<usize>,
}

fn sum_of(readings: &[f64], idx: &[usize]) -> f64 {
    idx.iter().filter_map(|&i| readings.get(i)).sum()
}

fn min_of(readings: &[f64], idx: &[usize]) -> f64 {
    idx.iter().filter_map(|&i| readings.get(i)).copied().fold(f64::INFINITY, f64::min)
}

impl RecoveryRules {
    /// Rules for `robot`'s sonar ring with the given thresholds (metres); a creep forward is
    /// allowed only while every front reading exceeds `creep_limit_m`.
    pub(crate) fn new(robot: &Robot, safe_zone_m: f64, front_clearance_m: f64, creep_limit_m: f64) -> Self {
        let mut rules = Self {
            safe_zone_m,
            front_clearance_m,
            creep_limit_m,
            front: Vec::new(),
            left: Vec::new(),
            right: Vec::new(),
            positive: Vec::new(),
            negative: Vec::new(),
        };
        for (i, s) in robot.sonars().iter().enumerate() {
            let h = crate::pose::wrap_angle(s.heading_deg.to_radians()).to_degrees();
            if h.abs() <= FRONT_SECTOR_DEG {
                rules.front.push(i);
            } else if h > 0.0 {
                rules.left.push(i);
            } else {
                rules.right.push(i);
            }
            if h > 0.0 {
                rules.positive.push(i);
            } else if h < 0.0 {
                rules.negative.push(i);
            }
        }
        rules
    }

    /// Whether `readings` are in the safe zone: every reading above the safe zone and every
    /// front reading above the front clearance.
    pub(crate) fn is_safe(&self, readings: &[f64]) -> bool {
        readings.iter().all(|&r| r > self.safe_zone_m)
            && self.front.iter().filter_map(|&i| readings.get(i)).all(|&r| r > self.front_clearance_m)
    }

    /// The smallest front reading (`f64::INFINITY` for a ring with no front sonar).
    pub(crate) fn front_min(&self, readings: &[f64]) -> f64 {
        min_of(readings, &self.front)
    }

    /// The more open side: `+1.0` (left) when the readings of left-pointing sonars sum to at
    /// least those of right-pointing ones, else `-1.0`.
    fn open_dir(&self, readings: &[f64]) -> f64 {
        if sum_of(readings, &self.positive) >= sum_of(readings, &self.negative) { 1.0 } else { -1.0 }
    }

    /// The next move: a pending bumper-forced move, else the reading rules (meant for readings
    /// that are not [`Self::is_safe`]).
    pub(crate) fn decide(&self, readings: &[f64], state: &mut RecoveryState) -> RecoveryMove {
        if let Some(forced) = state.forced.iter_mut().find_map(Option::take) {
            return match forced {
                Forced::Move(mv) => mv,
                Forced::TurnOpen => state.turn(self.open_dir(readings), false),
            };
        }
        let front = self.front_min(readings);
        if front <= self.front_clearance_m {
            let open = self.open_dir(readings);
            return match state.last {
                // A stopped turn: make room first.
                Some((RecoveryMove::Turn(_), true)) => RecoveryMove::BackOff,
                // Backing off is blocked: turn instead; if turning was blocked too, the robot is
                // wedged: creep forward when there is room, else try the other way.
                Some((RecoveryMove::BackOff, true)) => {
                    if state.turn_blocked && front > self.creep_limit_m {
                        RecoveryMove::Creep
                    } else {
                        let flip = state.turn_blocked;
                        state.turn_blocked = false;
                        state.turn(open, flip)
                    }
                }
                // After a creep, turn again, the other way if the last turn was blocked.
                Some((RecoveryMove::Creep, _)) => {
                    let flip = state.turn_blocked;
                    state.turn_blocked = false;
                    state.turn(open, flip)
                }
                _ if front < self.safe_zone_m => RecoveryMove::BackOff,
                _ => state.turn(open, false),
            };
        }
        // The front is clear: something is close at a side. A veer the bumper stopped makes
        // room first; otherwise veer away from the nearer side.
        if let Some((RecoveryMove::Veer(_), true)) = state.last {
            return RecoveryMove::BackOff;
        }
        let left = min_of(readings, &self.left);
        let right = min_of(readings, &self.right);
        RecoveryMove::Veer(if left <= right { -1.0 } else { 1.0 })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::RobotConfig;

    fn rules() -> RecoveryRules {
        let robot = Robot::new(&RobotConfig::p2dx()).expect("p2dx");
        RecoveryRules::new(&robot, 0.25, 0.5, 0.2)
    }

    #[test]
    fn pioneer_front_sonars_are_indices_2_to_5() {
        let r = rules();
        assert_eq!(r.front, vec![2, 3, 4, 5]);
        assert_eq!(r.left, vec![0, 1]);
        assert_eq!(r.right, vec![6, 7]);
    }

    #[test]
    fn safe_needs_all_above_safe_zone_and_front_above_clearance() {
        let r = rules();
        assert!(r.is_safe(&[1.0; 8]));
        let mut x = [1.0; 8];
        x[0] = 0.25;
        assert!(!r.is_safe(&x), "a side reading at the safe zone");
        let mut x = [1.0; 8];
        x[3] = 0.45;
        assert!(!r.is_safe(&x), "a front reading under the front clearance");
        let mut x = [1.0; 8];
        x[1] = 0.45;
        assert!(r.is_safe(&x), "+50 deg is not a front sonar");
    }

    #[test]
    fn wall_ahead_close_backs_off_then_turns_towards_the_open_side() {
        let r = rules();
        let mut st = RecoveryState::default();
        // Wall ahead at 0.1 m, more room on the right.
        let x = [0.6, 0.5, 0.12, 0.1, 0.1, 0.15, 1.0, 1.5];
        assert_eq!(r.decide(&x, &mut st), RecoveryMove::BackOff);
        st.record(RecoveryMove::BackOff, false);
        let x = [0.7, 0.6, 0.35, 0.3, 0.3, 0.4, 1.0, 1.5];
        assert_eq!(r.decide(&x, &mut st), RecoveryMove::Turn(-1.0));
    }

    #[test]
    fn the_turn_direction_is_kept_for_the_whole_recovery() {
        let r = rules();
        let mut st = RecoveryState::default();
        let x = [2.0, 2.0, 0.4, 0.4, 0.4, 0.4, 1.0, 1.0];
        assert_eq!(r.decide(&x, &mut st), RecoveryMove::Turn(1.0));
        st.record(RecoveryMove::Turn(1.0), false);
        let x = [1.0, 1.0, 0.4, 0.4, 0.4, 0.4, 2.0, 2.0];
        assert_eq!(r.decide(&x, &mut st), RecoveryMove::Turn(1.0), "no dithering");
    }

    #[test]
    fn side_obstacle_with_clear_front_veers_away() {
        let r = rules();
        let mut st = RecoveryState::default();
        let x = [0.14, 0.5, 1.0, 2.0, 2.0, 2.0, 2.0, 2.0];
        assert_eq!(r.decide(&x, &mut st), RecoveryMove::Veer(-1.0));
        let x = [2.0, 2.0, 1.0, 2.0, 2.0, 2.0, 0.5, 0.2];
        assert_eq!(r.decide(&x, &mut st), RecoveryMove::Veer(1.0));
    }

    #[test]
    fn a_blocked_turn_backs_off_and_a_blocked_back_off_turns_the_other_way() {
        let r = rules();
        let mut st = RecoveryState::default();
        let x = [2.0, 2.0, 0.4, 0.4, 0.4, 0.4, 1.0, 1.0];
        let first = r.decide(&x, &mut st);
        assert_eq!(first, RecoveryMove::Turn(1.0));
        st.record(first, true);
        assert_eq!(r.decide(&x, &mut st), RecoveryMove::BackOff);
        st.record(RecoveryMove::BackOff, true);
        // No room to creep forward (a front reading at the creep limit): turn the other way.
        let x = [2.0, 2.0, 0.4, 0.2, 0.4, 0.4, 1.0, 1.0];
        assert_eq!(r.decide(&x, &mut st), RecoveryMove::Turn(-1.0));
    }

    #[test]
    fn a_stopped_drive_backs_off_then_turns_away_from_the_contact_side() {
        let r = rules();
        let safe = [2.0; 8];
        let mut st = RecoveryState::after(Some(Bump::Drive { contact_y_m: Some(0.15) }));
        assert!(st.has_forced());
        assert_eq!(r.decide(&safe, &mut st), RecoveryMove::BackOff);
        assert_eq!(r.decide(&safe, &mut st), RecoveryMove::Turn(-1.0), "contact on the left");
        assert!(!st.has_forced());
        let mut st = RecoveryState::after(Some(Bump::Drive { contact_y_m: Some(-0.1) }));
        r.decide(&safe, &mut st);
        assert_eq!(r.decide(&safe, &mut st), RecoveryMove::Turn(1.0), "contact on the right");
    }

    #[test]
    fn a_stopped_turn_turns_back() {
        let r = rules();
        let mut st = RecoveryState::after(Some(Bump::Turn { dir: 1.0 }));
        assert_eq!(r.decide(&[2.0; 8], &mut st), RecoveryMove::Turn(-1.0));
        assert!(!st.has_forced());
    }

    #[test]
    fn wedged_in_a_corner_the_robot_creeps_forward_then_turns_the_other_way() {
        let r = rules();
        let mut st = RecoveryState::default();
        let x = [0.35, 0.33, 0.35, 0.46, 0.74, 1.9, 2.7, 1.6];
        let first = r.decide(&x, &mut st);
        assert_eq!(first, RecoveryMove::Turn(-1.0));
        st.record(first, true);
        assert_eq!(r.decide(&x, &mut st), RecoveryMove::BackOff);
        st.record(RecoveryMove::BackOff, true);
        assert_eq!(r.decide(&x, &mut st), RecoveryMove::Creep);
        st.record(RecoveryMove::Creep, false);
        assert_eq!(r.decide(&x, &mut st), RecoveryMove::Turn(1.0));
    }
}
