//! Goal seeking in a run (issue 18): the `task` key and `[goal]` table ([`config`]), the
//! rule-based arbitration between the learned avoider and the goal-seeking rule ([`arbiter`]),
//! and [`hook`], the goal task inside the run loop (inputs, which behaviour acts, rewards,
//! figures). The task itself — goals, reach, time-out, A*, SPL — is [`sonarq_sim::goal`].

pub mod arbiter;
pub mod config;
pub mod hook;

pub use config::{Coordination, GoalRunConfig, TaskKind};
pub use hook::{GOAL_STREAM, GoalHook, GoalStep, goal_rng};

#[cfg(test)]
mod tests;
