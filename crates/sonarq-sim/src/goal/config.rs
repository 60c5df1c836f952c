//! [`GoalConfig`]: every parameter of the goal task, its default, unit and validation.

use serde::{Deserialize, Serialize};

use crate::error::{Lower, Result, SimError, check_count, check_within};

/// Largest accepted `goal_radius_m`, `min_distance_m`, `clearance_m` and `distance_noise_m`.
pub const MAX_GOAL_LENGTH_M: f64 = 1000.0;

/// Most policy steps one goal may be given (`steps_per_goal`).
pub const MAX_STEPS_PER_GOAL: usize = 10_000_000;

/// Smallest and largest accepted `path_cell_m` (the A* grid's cell side), metres.
pub const PATH_CELL_RANGE_M: (f64, f64) = (0.02, 2.0);

/// Largest accepted `bearing_noise_deg`.
pub const MAX_BEARING_NOISE_DEG: f64 = 180.0;

/// Where the goals come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GoalSource {
    /// The world's named points when it has any (TOML `[[point]]`s, ARIA `Goal` cairns), else
    /// drawn goals (the default).
    #[default]
    Auto,
    /// The world's named points, in file order, cycling; a world without points is an error.
    Points,
    /// Seeded draws from the reachable free space, at least `min_distance_m` away.
    Drawn,
}

/// What the robot senses as its goal's distance and bearing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Guidance {
    /// The goal itself: straight-line distance and bearing (the default), as a compass and a
    /// range to a beacon would give them.
    #[default]
    Direct,
    /// A global planner's guidance on the world's map: the distance along the shortest path
    /// that keeps `clearance_m`, and the bearing of the point up to `lookahead_m` down a path
    /// that keeps to the middle of corridors (`inflation_m`,
    /// [`PathGrid::carrot`](super::PathGrid::carrot)) — the goal itself once it is in sight.
    Planned,
}

/// The goal task's parameters; `Default` gives the documented defaults.
///
/// In TOML (every key optional):
/// ```toml
/// goal_radius_m = 0.3
/// min_distance_m = 2.0
/// steps_per_goal = 600
/// source = "auto"          # or "points", "drawn"
/// clearance_m = 0.25
/// path_cell_m = 0.1
/// distance_noise_m = 0.0
/// bearing_noise_deg = 0.0
/// guidance = "direct"      # or "planned"
/// lookahead_m = 1.0
/// inflation_m = 0.8
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GoalConfig {
    /// A goal is reached when the robot's origin comes within this many metres. Default 0.3.
    pub goal_radius_m: f64,
    /// A drawn goal lies at least this many metres (straight line) from the robot. Default 2.0.
    pub min_distance_m: f64,
    /// Policy steps one goal is given; when they are spent it is a time-out and the next goal is
    /// drawn. Default 600 (60 m of driving at 0.1 m a step).
    pub steps_per_goal: usize,
    /// Where goals come from. Default [`GoalSource::Auto`].
    pub source: GoalSource,
    /// Clearance (metres) the shortest path and a drawn goal keep from every obstacle: the
    /// `p2dx`'s half-width of 0.19 m plus a margin. Default 0.25.
    pub clearance_m: f64,
    /// Cell side (metres) of the grid the shortest path is searched on. Default 0.1.
    pub path_cell_m: f64,
    /// Standard deviation (metres) of Gaussian noise on the sensed goal distance. Default 0.
    pub distance_noise_m: f64,
    /// Standard deviation (degrees) of Gaussian noise on the sensed goal bearing. Default 0.
    pub bearing_noise_deg: f64,
    /// What is sensed: the goal, or a planner's guidance toward it. Default [`Guidance::Direct`].
    pub guidance: Guidance,
    /// Planned guidance: how far down the path (metres) the sensed bearing points.
    /// Default 1.0.
    pub lookahead_m: f64,
    /// Planned guidance: paths through cells closer than this many metres to an obstacle cost
    /// more ([`PathGrid::inflated_field`](super::PathGrid::inflated_field)), so the guidance
    /// keeps to the middle of corridors; 0 follows the shortest path. Default 0.8.
    pub inflation_m: f64,
}

impl Default for GoalConfig {
    fn default() -> Self {
        Self {
            goal_radius_m: 0.3,
            min_distance_m: 2.0,
            steps_per_goal: 600,
            source: GoalSource::Auto,
            clearance_m: 0.25,
            path_cell_m: 0.1,
            distance_noise_m: 0.0,
            bearing_noise_deg: 0.0,
            guidance: Guidance::Direct,
            lookahead_m: 1.0,
            inflation_m: 0.8,
        }
    }
}

impl GoalConfig {
    /// Checks every field, naming the first bad one, its value and the limit it breaks.
    pub fn validate(&self) -> Result<()> {
        check_within("goal_radius_m", self.goal_radius_m, (0.0, Lower::Open), MAX_GOAL_LENGTH_M)?;
        check_within("min_distance_m", self.min_distance_m, (0.0, Lower::Closed), MAX_GOAL_LENGTH_M)?;
        if self.min_distance_m <= self.goal_radius_m {
            return Err(SimError::config(
                "min_distance_m",
                self.min_distance_m,
                format!(
                    "must exceed goal_radius_m = {} (a drawn goal would be reached at once)",
                    self.goal_radius_m
                ),
            ));
        }
        check_count("steps_per_goal", self.steps_per_goal, 1, MAX_STEPS_PER_GOAL)?;
        check_within("clearance_m", self.clearance_m, (0.0, Lower::Closed), MAX_GOAL_LENGTH_M)?;
        let (lo, hi) = PATH_CELL_RANGE_M;
        check_within("path_cell_m", self.path_cell_m, (lo, Lower::Closed), hi)?;
        check_within("distance_noise_m", self.distance_noise_m, (0.0, Lower::Closed), MAX_GOAL_LENGTH_M)?;
        check_within(
            "bearing_noise_deg",
            self.bearing_noise_deg,
            (0.0, Lower::Closed),
            MAX_BEARING_NOISE_DEG,
        )?;
        check_within("lookahead_m", self.lookahead_m, (0.0, Lower::Open), MAX_GOAL_LENGTH_M)?;
        check_within("inflation_m", self.inflation_m, (0.0, Lower::Closed), MAX_GOAL_LENGTH_M)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_bad_values_name_key_value_and_limit() {
        GoalConfig::default().validate().unwrap();
        let bad = |c: GoalConfig| c.validate().unwrap_err().to_string();
        let msg = bad(GoalConfig { goal_radius_m: 0.0, ..GoalConfig::default() });
        assert!(msg.contains("goal_radius_m") && msg.contains("(0, 1000]"), "{msg}");
        let msg = bad(GoalConfig { min_distance_m: 0.2, ..GoalConfig::default() });
        assert!(
            msg.contains("min_distance_m") && msg.contains("0.2") && msg.contains("goal_radius_m"),
            "{msg}"
        );
        let msg = bad(GoalConfig { steps_per_goal: 0, ..GoalConfig::default() });
        assert!(msg.contains("steps_per_goal") && msg.contains("[1, 10000000]"), "{msg}");
        let msg = bad(GoalConfig { path_cell_m: 0.001, ..GoalConfig::default() });
        assert!(msg.contains("path_cell_m") && msg.contains("0.001"), "{msg}");
        let msg = bad(GoalConfig { bearing_noise_deg: f64::NAN, ..GoalConfig::default() });
        assert!(msg.contains("bearing_noise_deg") && msg.contains("NaN"), "{msg}");
        let msg = bad(GoalConfig { lookahead_m: 0.0, ..GoalConfig::default() });
        assert!(msg.contains("lookahead_m") && msg.contains("(0, 1000]"), "{msg}");
    }
}
