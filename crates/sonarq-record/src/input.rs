//! The plain data the recorder takes: the scene once, then steps and events. (Recovery poses are
//! `[x, y, theta]` arrays; window metrics are any serde row.)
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
    /// Maximum range, metres (a sonar whose rays all have no echo is drawn as a grey cone to it).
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
    /// The moving obstacles' shapes, in the order [`StepRecord::movers`] gives their centres
    /// (none: no `/movers` topic).
    #[serde(default)]
    pub movers: Vec<MoverOutline>,
}

/// A moving obstacle's shape (it keeps its orientation as it moves).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum MoverOutline {
    /// A disc.
    Circle {
        /// Radius, metres.
        radius_m: f64,
    },
    /// An axis-aligned rectangle.
    Box {
        /// Full size `[width, height]`, metres.
        size_m: [f64; 2],
    },
}

/// One policy step as the recorder sees it. Borrowed slices: building one costs nothing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepRecord<'a> {
    /// Policy step index (from 0, increasing).
    pub step: u64,
    /// Robot pose after the step: `[x, y, theta]`, metres and radians.
    pub pose: [f64; 3],
    /// Every sonar's ray ranges at the pose after the step, metres: sonar 0's rays first, then
    /// sonar 1's, … Within a sonar, ray `j` of `n` lies at bearing `−beam/2 + j·beam/(n−1)` from
    /// the sonar's axis, i.e. from the clockwise (right) edge of the cone to the
    /// counter-clockwise (left) edge. A ray with no echo is `f64::INFINITY` (logged as NaN, which
    /// Foxglove does not draw); NaN, −∞ and negative ranges are errors.
    pub ray_ranges: &'a [f64],
    /// The raw readings the agent coded to choose this step's action, metres (sensed at the pose
    /// before the step; one per sonar in the paper's agent). Logged on `/agent` as `readings_m`.
    pub readings_m: &'a [f64],
    /// The coded input vector the agent acted on (coded from `readings_m`). Logged on `/agent`
    /// as `x`, exactly.
    pub x: &'a [f64],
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
    /// Every mover's centre `[x, y]` after the step, metres, in [`SceneInfo::movers`]' order
    /// (empty in a world without movers). Logged on `/movers`.
    pub movers: &'a [[f64; 2]],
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
    ExternalReset {
        /// Recovery moves tried before giving up.
        moves: u32,
    },
    /// The goal task's goal was reached.
    GoalReached {
        /// Policy steps spent on the goal.
        steps: u32,
    },
    /// The goal task's goal ran out of steps.
    GoalTimedOut {
        /// Policy steps spent on the goal (its budget).
        steps: u32,
    },
    /// The goal was given up because the robot was placed elsewhere.
    GoalAbandoned {
        /// Policy steps spent on the goal.
        steps: u32,
    },
}

/// The goal task's current goal, logged on `/goal` as a ring on the floor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GoalMarker {
    /// The goal's position, metres.
    pub position_m: [f64; 2],
    /// The reach radius, metres (positive).
    pub radius_m: f64,
}

/// A run event, logged on `/events` as a `foxglove.Log`.
///
/// The logged text says each thing once: `step <step>: <what kind says>`, then `; <detail>` when
/// a detail is given — e.g. `step 140: failure: bumper`, `step 140: recovered after 3 moves`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Event {
    /// Policy step the event belongs to (sets its log time).
    pub step: u64,
    /// What happened (sets the log level and the text: failure WARNING, recovery INFO, external
    /// reset ERROR, goal reached INFO, goal timed out WARNING, goal abandoned INFO).
    pub kind: EventKind,
    /// Anything the kind does not already say; empty for none. Do not repeat the step or the
    /// kind here: the recorder writes them.
    pub detail: String,
}

/// An occupancy map to log on `/map` as a `foxglove.Grid`: cells row-major from the bottom row
/// (smallest y), x fastest, each a ROS `OccupancyGrid` value (−1 unknown, 0 free, 100 occupied).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapGrid<'a> {
    /// World position of the grid's lower-left corner, metres.
    pub origin_m: [f64; 2],
    /// Side of a square cell, metres (positive).
    pub resolution_m: f64,
    /// Cells per row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// `width × height` values in −1..=100.
    pub occupancy: &'a [i8],
}
