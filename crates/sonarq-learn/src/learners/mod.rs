//! Every learner, one file each, and [`AnyLearner`], the registry that picks one at run time.
//!
//! - [`kohonen`]: the paper's [`Agent`] (Kohonen winner-take-all states, a Q-table with
//!   replacing traces);
//! - [`grid`]: [`GridQ`], tabular Q(λ) over a uniform grid of the coded inputs;
//! - [`linear`]: [`LinearQ`], linear Q(λ) over tile-coding features;
//! - [`grow`]: [`GrowQ`], the Kohonen agent growing its clusters on demand.
//!
//! Each implements [`Learner`] and saves a checkpoint through the one envelope of
//! [`checkpoint`]; [`AnyLearner::load`] reads any of them, dispatching on the
//! header: a Kohonen `agent.json` (`"format": "sonarq-agent"`) loads exactly as before; the
//! others are `"format": "sonarq-learner"` with a `learner` kind tag.

pub mod grid;
pub mod grow;
pub mod kohonen;
pub mod linear;

use std::path::Path;

pub use self::grid::{GridConfig, GridQ};
pub use self::grow::{GrowConfig, GrowQ};
pub use self::kohonen::Agent;
pub use self::linear::{LinearConfig, LinearQ, TraceKind};
use crate::checkpoint;
use crate::config::AgentConfig;
use crate::error::Result;
pub use crate::learner::LearnerKind;
use crate::learner::{Decision, FailureUpdate, Learner};

/// Any learner, for code that picks one at run time (checkpoint loading, Python).
#[derive(Debug, Clone, PartialEq)]
pub enum AnyLearner {
    /// The paper's Kohonen agent.
    Kohonen(Agent),
    /// Tabular Q(λ) over a uniform grid.
    Grid(GridQ),
    /// Linear Q(λ) over tile coding.
    Linear(LinearQ),
    /// The growing Kohonen agent.
    Grow(GrowQ),
}

impl From<Agent> for AnyLearner {
    fn from(a: Agent) -> Self {
        Self::Kohonen(a)
    }
}

impl From<GridQ> for AnyLearner {
    fn from(g: GridQ) -> Self {
        Self::Grid(g)
    }
}

impl From<LinearQ> for AnyLearner {
    fn from(l: LinearQ) -> Self {
        Self::Linear(l)
    }
}

impl From<GrowQ> for AnyLearner {
    fn from(g: GrowQ) -> Self {
        Self::Grow(g)
    }
}

macro_rules! each {
    ($self:expr, $l:ident => $body:expr) => {
        match $self {
            AnyLearner::Kohonen($l) => $body,
            AnyLearner::Grid($l) => $body,
            AnyLearner::Linear($l) => $body,
            AnyLearner::Grow($l) => $body,
        }
    };
}

impl AnyLearner {
    /// Reads any checkpoint (at most
    /// [`MAX_CHECKPOINT_BYTES`](crate::checkpoint::MAX_CHECKPOINT_BYTES)): a Kohonen
    /// `agent.json` or another learner's.
    pub fn load(path: &Path) -> Result<Self> {
        Self::from_checkpoint_json(&checkpoint::read_text(path)?, path)
    }

    /// Parses checkpoint text of any kind, dispatching on its header (validated once); `path`
    /// only labels errors.
    pub fn from_checkpoint_json(text: &str, path: &Path) -> Result<Self> {
        match checkpoint::kind_of(text, path)? {
            LearnerKind::Kohonen => checkpoint::body_of(text, path).map(Self::Kohonen),
            LearnerKind::Grid => checkpoint::body_of(text, path).map(Self::Grid),
            LearnerKind::Linear => checkpoint::body_of(text, path).map(Self::Linear),
            LearnerKind::Grow => checkpoint::body_of(text, path).map(Self::Grow),
        }
    }
}

impl Learner for AnyLearner {
    fn kind(&self) -> LearnerKind {
        each!(self, l => l.kind())
    }

    fn agent_config(&self) -> &AgentConfig {
        each!(self, l => l.agent_config())
    }

    fn size(&self) -> usize {
        each!(self, l => l.size())
    }

    fn step(&mut self, x: &[f64], reward: f64) -> Result<Decision> {
        each!(self, l => Learner::step(l, x, reward))
    }

    fn fail(&mut self, x: &[f64], reward: f64) -> Result<FailureUpdate> {
        each!(self, l => Learner::fail(l, x, reward))
    }

    fn reset_traces(&mut self) {
        each!(self, l => Learner::reset_traces(l));
    }

    fn set_epsilon(&mut self, epsilon: f64) {
        each!(self, l => Learner::set_epsilon(l, epsilon));
    }

    fn act(&mut self, x: &[f64]) -> Result<Decision> {
        each!(self, l => Learner::act(l, x))
    }

    fn q_row(&self, state: usize) -> &[f64] {
        each!(self, l => l.q_row(state))
    }

    fn checkpoint_json_with(&self, context: Option<&serde_json::Value>) -> String {
        each!(self, l => l.checkpoint_json_with(context))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_kohonen_agent_json_loads_as_any_learner_unchanged() {
        let agent = Agent::new(AgentConfig { n_clusters: 7, ..AgentConfig::default() }, 3).unwrap();
        let text = agent.to_checkpoint_json();
        let any = AnyLearner::from_checkpoint_json(&text, Path::new("a.json")).unwrap();
        assert_eq!(any, AnyLearner::Kohonen(agent));
        assert_eq!(any.checkpoint_json(), text, "the same bytes back");
        let err =
            AnyLearner::from_checkpoint_json(r#"{"format": "sonarq-agent", "version": 99}"#, Path::new("b"))
                .unwrap_err()
                .to_string();
        assert!(err.contains("version 99"), "{err}");
        let err = AnyLearner::from_checkpoint_json(
            r#"{"format": "sonarq-learner", "version": 1, "learner": "dqn"}"#,
            Path::new("c"),
        )
        .unwrap_err()
        .to_string();
        assert!(err.contains("dqn"), "{err}");
    }
}
