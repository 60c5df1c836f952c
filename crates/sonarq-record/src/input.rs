//! The plain data the recorder takes: the scene once, then steps, events and window metrics.
//!
//! Nothing here knows the simulator or the agent: the caller (the `sonarq` facade) copies its
//! state into these structs. SI units throughout: metres, radians, world frame x right, y up,
//! headings counter-clockwise from +x.

use serde::{Deserialize, Serialize};

/// One sonar of the robot, in the robot frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SonarInfo {
    /// Transducer position along the robot's heading, metres.
    pub x: f64,
    /// Transducer position to the robot's left, metres.
    pub y: f64,
    /// Beam axis, radians counter-clockwise from the robot's heading.
    pub heading_rad: f64,
    /// Full cone width, radians (the rays span −beam/2 … +beam/2 about the axis).
    pub beam_width_rad: f64,
    /// Rays sampling the cone (≥ 1).
    pub rays: usize,
    /// Maximum range, metres (a ray with no echo reads this).
    pub max_range_m: f64,
}

/// What the recording shows that does not change during a run.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SceneInfo {
    /// The world's name, shown in the recording's metadata.
    pub world_name: String,
    /// Wall segments `[x1, y1, x2, y2]`, metres, world frame.
    pub segments: Vec<[f64; 4]>,
    /// The robot's footprint polygon `[x, y]`, metres, robot frame (empty: no outline drawn).
    pub footprint: Vec<[f64; 2]>,
    /// The sonars, index 0 first (`sonar_0`, `/sonar/0`).
    pub sonars: Vec<SonarInfo>,
}

/// One policy step as the recorder sees it. Borrowed slices: building one costs nothing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepRecord<'a> {
    /// Policy step index (from 0, increasing).
    pub step: u64,
    /// Robot pose after the step: `[x, y, theta]`, metres and radians.
    pub pose: [f64; 3],
    /// Every sonar's ray ranges, metres: sonar 0's rays first, then sonar 1's, … Within a sonar,
    /// ray `j` of `n` lies at bearing `−beam/2 + j·beam/(n−1)` from the sonar's axis, i.e. from the
    /// clockwise (right) edge of the cone to the counter-clockwise (left) edge.
    pub ray_ranges: &'a [f64],
    /// Winning Kohonen cluster.
    pub cluster: usize,
    /// Action taken.
    pub action: usize,
    /// TD error of this step's update; `None` when no update was made.
    pub td_error: Option<f64>,
    /// `Q[cluster, ·]` after the step.
    pub q_row: &'a [f64],
    /// Reward of the step.
    pub reward: f64,
}

/// What happened, for `/events`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum EventKind {
    /// A failure: the bumper fired and/or a reading fell under the danger zone.
    Failure {
        /// The bumper fired.
        bumped: bool,
        /// A sonar reading fell under the danger zone.
        danger: bool,
    },
    /// The recovery rules freed the robot.
    Recovery {
        /// Recovery moves it took.
        moves: u32,
    },
    /// The recovery rules gave up and the robot was placed at a random free pose.
    ExternalReset,
}

/// A run event, logged on `/events` as a `foxglove.Log`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Event {
    /// Policy step the event belongs to (sets its log time).
    pub step: u64,
    /// What happened (sets the log level: failure WARNING, recovery INFO, external reset ERROR).
    pub kind: EventKind,
    /// Free text; empty gives a default description of `kind`.
    pub message: String,
}

/// Training metrics over one window of steps (DESIGN.md, "Training runs").
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct WindowMetrics {
    /// Window index, from 0.
    pub window: u64,
    /// Last policy step the window covers (sets the log time).
    pub end_step: u64,
    /// Policy steps in the window.
    pub steps: u64,
    /// Path length driven by policy actions, metres.
    pub distance_m: f64,
    /// Failures (bumper + danger zone).
    pub failures: u64,
    /// Bumper hits among the failures.
    pub collisions: u64,
    /// Danger-zone failures among the failures.
    pub danger_zone: u64,
    /// Times the robot was placed at a random free pose.
    pub external_resets: u64,
    /// `distance_m / max(failures, 1)`.
    pub mean_distance_between_failures_m: f64,
    /// Fraction of the world's free 0.5 m cells that the robot's centre visited.
    pub coverage: f64,
}
