//! The goal-seeking task (issue 18): goals from a world's named points or drawn from its free
//! space, reached within a radius or timed out after a step budget, sensed as distance and
//! bearing in the robot's frame, scored by success rate, failures per goal and SPL over the
//! shortest path that A* finds on a clearance grid. Nothing here changes an [`Env`](crate::Env):
//! the task watches the robot's poses from beside it, with its own RNG stream.
//!
//! | module | job |
//! |---|---|
//! | `config` | [`GoalConfig`], [`GoalSource`], [`Guidance`] and their validation |
//! | `path` | [`PathGrid`]: the clearance grid, A*, the pulled shortest path and the planner's carrot |
//! | `draw` | [`draw_goal`]: a seeded goal among the reachable cells far enough away |
//! | `sense` | [`GoalReading`]: distance and bearing in the robot's frame, with noise |
//! | `stats` | [`FinishedGoal`], [`GoalStats`], [`GoalSummary`] and SPL |
//! | `task` | [`GoalTask`]: one goal at a time, reach and time-out |

mod config;
mod draw;
mod path;
mod sense;
mod stats;
mod task;

pub use config::{
    GoalConfig, GoalSource, Guidance, MAX_BEARING_NOISE_DEG, MAX_GOAL_LENGTH_M, MAX_STEPS_PER_GOAL,
    PATH_CELL_RANGE_M,
};
pub use draw::draw_goal;
pub use path::{MAX_PATH_CELLS, PathGrid};
pub use sense::GoalReading;
pub use stats::{FinishedGoal, GoalEnd, GoalStats, GoalSummary};
pub use task::GoalTask;

#[cfg(test)]
mod tests;
