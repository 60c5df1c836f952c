//! What every learner is to the training loop: the [`Learner`] trait, the [`Decision`] of a step
//! and the [`FailureUpdate`] of a failure, and [`LearnerKind`], the name each learner goes by in
//! configs, summaries and checkpoints. The learners themselves, and
//! [`AnyLearner`](crate::AnyLearner) over them, are in the `learners` module above this one.
//!
//! Every learner takes the coarse-coded input `x` (eq. 12, in `[−1, 1]`), follows DESIGN.md's
//! update order (act, then update with the traces of the previous step), is seeded and
//! bit-deterministic, and saves a versioned JSON checkpoint (the `checkpoint` module's envelope).

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::config::AgentConfig;
use crate::error::{LearnError, Result};
use sonarq_io::write_atomic;

/// What one learning step decided.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decision {
    /// The action to take.
    pub action: usize,
    /// The winning cluster (discrete state).
    pub cluster: usize,
    /// The TD error δ of this step's Q update; `None` on the first step of a trial.
    pub td_error: Option<f64>,
}

/// What a failure update did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FailureUpdate {
    /// The winning cluster of the failure input.
    pub cluster: usize,
    /// The TD error δ of the terminal update; `None` if the trial had no previous step.
    pub td_error: Option<f64>,
}

/// Which learner a run uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum LearnerKind {
    /// The paper's: Kohonen winner-take-all states and a Q-table with replacing traces.
    #[default]
    Kohonen,
    /// Tabular Q(λ) over a uniform grid of the coded inputs (no clustering).
    Grid,
    /// Linear Q(λ) over tile-coding features (a continuous representation).
    Linear,
    /// The Kohonen agent with an adaptive number of clusters (grown on demand).
    Grow,
}

impl LearnerKind {
    /// Every kind, in a fixed order.
    pub const ALL: [Self; 4] = [Self::Kohonen, Self::Grid, Self::Linear, Self::Grow];

    /// Parses a learner name: `kohonen`, `grid`, `linear` or `grow`.
    pub fn from_name(name: &str) -> Result<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name).ok_or_else(|| LearnError::InvalidConfig {
            field: "learner",
            value: format!("{name:?}"),
            reason: "expected one of kohonen, grid, linear, grow",
        })
    }

    /// The canonical name, as written in configs, summaries and checkpoints.
    pub fn name(self) -> &'static str {
        match self {
            Self::Kohonen => "kohonen",
            Self::Grid => "grid",
            Self::Linear => "linear",
            Self::Grow => "grow",
        }
    }
}

/// What the training loop needs of a learner. Implemented by [`Agent`](crate::Agent),
/// [`GridQ`](crate::GridQ), [`LinearQ`](crate::LinearQ), [`GrowQ`](crate::GrowQ) and
/// [`AnyLearner`](crate::AnyLearner); the loop is generic over it, so each learner's loop is
/// compiled on its own (static dispatch).
pub trait Learner {
    /// Which learner this is.
    fn kind(&self) -> LearnerKind;

    /// The shared parameters (α, γ, λ, policy, inputs L, actions M, ...).
    fn agent_config(&self) -> &AgentConfig;

    /// Discrete states (Kohonen clusters, grid cells) or, for [`LinearQ`](crate::LinearQ),
    /// features.
    fn size(&self) -> usize;

    /// One learning step with coded input `x` and the reward of the previous action.
    fn step(&mut self, x: &[f64], reward: f64) -> Result<Decision>;

    /// The failure step (terminal update; traces and the previous step cleared).
    fn fail(&mut self, x: &[f64], reward: f64) -> Result<FailureUpdate>;

    /// Ends a trial without a terminal update: traces zero, no previous step.
    fn reset_traces(&mut self);

    /// Sets the exploration probability of `epsilon_greedy` ([`AgentConfig::set_epsilon`]): what
    /// an ε schedule calls as training goes on (sonarq's loop sets the configured value back at
    /// the end, so a checkpoint matches its run's config).
    fn set_epsilon(&mut self, epsilon: f64);

    /// The greedy action for `x` and its state, without learning or random draws (evaluation);
    /// `td_error` is `None`.
    fn act(&mut self, x: &[f64]) -> Result<Decision>;

    /// The action values of `state` (a [`Decision::cluster`] of the latest call), for recording.
    ///
    /// [`LinearQ`](crate::LinearQ) has no table: it returns the values of its latest input,
    /// whatever `state`.
    fn q_row(&self, state: usize) -> &[f64];

    /// The checkpoint as JSON text, with the application's `context` (what it was trained with,
    /// opaque to the learner, which the checkpoint module's `context_of` reads back)
    /// when given.
    fn checkpoint_json_with(&self, context: Option<&serde_json::Value>) -> String;

    /// The checkpoint as JSON text, without a context.
    fn checkpoint_json(&self) -> String {
        self.checkpoint_json_with(None)
    }

    /// Writes the checkpoint (with `context`, if given) to `path` atomically (temp file, fsync,
    /// rename).
    fn save_checkpoint_with(&self, path: &Path, context: Option<&serde_json::Value>) -> Result<()> {
        write_atomic(path, self.checkpoint_json_with(context).as_bytes())
            .map_err(|source| LearnError::Io { path: path.to_owned(), source })
    }

    /// Writes the checkpoint to `path` atomically, without a context.
    fn save_checkpoint(&self, path: &Path) -> Result<()> {
        self.save_checkpoint_with(path, None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn learner_names_round_trip_and_unknown_names_are_named() {
        for k in LearnerKind::ALL {
            assert_eq!(LearnerKind::from_name(k.name()).unwrap(), k);
        }
        let msg = LearnerKind::from_name("dqn").unwrap_err().to_string();
        assert!(msg.contains("dqn") && msg.contains("learner"), "{msg}");
    }
}
