//! Goal seeking in a run (issue 18): the rule-based arbitration between the learned avoider and
//! the goal-seeking rule ([`arbiter`]), and [`hook`], the goal task inside the run loop (inputs,
//! which behaviour acts, rewards, figures). The `task` key and `[goal]` table are
//! [`crate::config::goal`]; `eval --agent` finds the task in the agent's run folder
//! (`trained::adopt_training_run`). The task itself — goals, reach, time-out, A*, SPL — is [`sonarq_sim::goal`].

pub mod arbiter;
pub mod hook;

pub use crate::config::goal::{Coordination, GoalRunConfig, TaskKind};
pub use hook::{GOAL_STREAM, GoalHook, GoalStep, goal_rng};
