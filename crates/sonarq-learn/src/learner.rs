//! One interface over every learner: the paper's Kohonen [`Agent`] and the baselines it is
//! compared with, [`GridQ`] (tabular Q(λ) over a uniform grid) and [`LinearQ`] (linear Q(λ) over
//! tile-coding features).
//!
//! Every learner takes the coarse-coded input `x` (eq. 12, in `[−1, 1]`), follows DESIGN.md's
//! update order (act, then update with the traces of the previous step), is seeded and
//! bit-deterministic, and saves a versioned JSON checkpoint. [`AnyLearner::load`] reads any of
//! them: a Kohonen `agent.json` (`"format": "sonarq-agent"`) loads exactly as before; the
//! baselines are `"format": "sonarq-learner"` with a `learner` kind tag.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::agent::{Agent, Decision, FailureUpdate};
use crate::config::AgentConfig;
use crate::error::{LearnError, Result};
use crate::grid_q::GridQ;
use crate::grow_q::GrowQ;
use crate::linear_q::LinearQ;
use sonarq_io::write_atomic;

/// The `format` field of a baseline learner's checkpoint (the Kohonen agent keeps its own).
pub const LEARNER_FORMAT: &str = "sonarq-learner";
/// The baseline checkpoint format version this build reads and writes.
pub const LEARNER_VERSION: u64 = 1;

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
        match name {
            "kohonen" => Ok(Self::Kohonen),
            "grid" => Ok(Self::Grid),
            "linear" => Ok(Self::Linear),
            "grow" => Ok(Self::Grow),
            _ => Err(LearnError::InvalidConfig {
                field: "learner",
                value: format!("{name:?}"),
                reason: "expected one of kohonen, grid, linear, grow",
            }),
        }
    }

    /// The canonical name, as written in configs and summaries.
    pub fn name(self) -> &'static str {
        match self {
            Self::Kohonen => "kohonen",
            Self::Grid => "grid",
            Self::Linear => "linear",
            Self::Grow => "grow",
        }
    }
}

/// What the training loop needs of a learner. Implemented by [`Agent`], [`GridQ`], [`LinearQ`]
/// and [`AnyLearner`]; the loop is generic over it, so each learner's loop is compiled on its
/// own (static dispatch).
pub trait Learner {
    /// Which learner this is.
    fn kind(&self) -> LearnerKind;

    /// The shared parameters (α, γ, λ, policy, inputs L, actions M, ...).
    fn agent_config(&self) -> &AgentConfig;

    /// Discrete states (Kohonen clusters, grid cells) or, for [`LinearQ`], features.
    fn size(&self) -> usize;

    /// One learning step with coded input `x` and the reward of the previous action.
    fn step(&mut self, x: &[f64], reward: f64) -> Result<Decision>;

    /// The failure step (terminal update; traces and the previous step cleared).
    fn fail(&mut self, x: &[f64], reward: f64) -> Result<FailureUpdate>;

    /// Ends a trial without a terminal update: traces zero, no previous step.
    fn reset_traces(&mut self);

    /// The greedy action for `x` and its state, without learning or random draws (evaluation);
    /// `td_error` is `None`.
    fn act(&mut self, x: &[f64]) -> Result<Decision>;

    /// The action values of `state` (a [`Decision::cluster`] of the latest call), for recording.
    ///
    /// [`LinearQ`] has no table: it returns the values of its latest input, whatever `state`.
    fn q_row(&self, state: usize) -> &[f64];

    /// The checkpoint as JSON text.
    fn checkpoint_json(&self) -> String;

    /// Writes the checkpoint to `path` atomically.
    fn save_checkpoint(&self, path: &Path) -> Result<()> {
        write_atomic(path, self.checkpoint_json().as_bytes())
            .map_err(|source| LearnError::Io { path: path.to_owned(), source })
    }
}

impl Learner for Agent {
    fn kind(&self) -> LearnerKind {
        LearnerKind::Kohonen
    }

    fn agent_config(&self) -> &AgentConfig {
        self.config()
    }

    fn size(&self) -> usize {
        self.config().n_clusters
    }

    fn step(&mut self, x: &[f64], reward: f64) -> Result<Decision> {
        Agent::step(self, x, reward)
    }

    fn fail(&mut self, x: &[f64], reward: f64) -> Result<FailureUpdate> {
        Agent::fail(self, x, reward)
    }

    fn reset_traces(&mut self) {
        Agent::reset_traces(self);
    }

    fn act(&mut self, x: &[f64]) -> Result<Decision> {
        let cluster = self.winner(x)?;
        Ok(Decision { action: self.table().greedy(cluster), cluster, td_error: None })
    }

    fn q_row(&self, state: usize) -> &[f64] {
        self.table().row(state)
    }

    fn checkpoint_json(&self) -> String {
        self.to_checkpoint_json()
    }
}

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

impl From<GrowQ> for AnyLearner {
    fn from(g: GrowQ) -> Self {
        Self::Grow(g)
    }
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
    /// Reads any checkpoint: a Kohonen `agent.json` or a baseline learner's.
    pub fn load(path: &Path) -> Result<Self> {
        Self::from_checkpoint_json(&crate::checkpoint::read_checkpoint(path)?, path)
    }

    /// Parses checkpoint text of any kind, dispatching on `format` (and `learner`); `path` only
    /// labels errors.
    pub fn from_checkpoint_json(text: &str, path: &Path) -> Result<Self> {
        let bad = |reason: String| LearnError::Checkpoint { path: path.to_owned(), reason };
        let value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| bad(format!("not valid JSON ({e})")))?;
        let format = value.get("format").and_then(serde_json::Value::as_str);
        if format != Some(LEARNER_FORMAT) {
            // The Kohonen agent's own format, checked (and reported) by its loader.
            return Agent::from_checkpoint_json(text, path).map(Self::Kohonen);
        }
        let kind = value.get("learner").and_then(serde_json::Value::as_str).unwrap_or("");
        match kind {
            "grid" => GridQ::from_checkpoint_json(text, path).map(Self::Grid),
            "linear" => LinearQ::from_checkpoint_json(text, path).map(Self::Linear),
            "grow" => GrowQ::from_checkpoint_json(text, path).map(Self::Grow),
            other => Err(bad(format!("unknown `learner` {other:?} (expected grid, linear or grow)"))),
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

    fn act(&mut self, x: &[f64]) -> Result<Decision> {
        each!(self, l => Learner::act(l, x))
    }

    fn q_row(&self, state: usize) -> &[f64] {
        each!(self, l => l.q_row(state))
    }

    fn checkpoint_json(&self) -> String {
        each!(self, l => l.checkpoint_json())
    }
}

/// Checks the header of a baseline checkpoint: `format`, `version` and the `learner` tag.
pub(crate) fn check_learner_header(value: &serde_json::Value, kind: LearnerKind, path: &Path) -> Result<()> {
    let bad = |reason: String| LearnError::Checkpoint { path: path.to_owned(), reason };
    if value.get("format").and_then(serde_json::Value::as_str) != Some(LEARNER_FORMAT) {
        return Err(bad(format!("missing or wrong `format` (expected \"{LEARNER_FORMAT}\")")));
    }
    match value.get("version").and_then(serde_json::Value::as_u64) {
        Some(LEARNER_VERSION) => {}
        Some(found) => {
            return Err(LearnError::CheckpointVersion {
                path: path.to_owned(),
                found,
                supported: LEARNER_VERSION,
            });
        }
        None => return Err(bad("missing or non-integer `version`".to_owned())),
    }
    if value.get("learner").and_then(serde_json::Value::as_str) != Some(kind.name()) {
        return Err(bad(format!("missing or wrong `learner` (expected \"{}\")", kind.name())));
    }
    Ok(())
}

/// Checks a reward is finite (the same rule as [`Agent`]).
pub(crate) fn check_reward(reward: f64) -> Result<()> {
    if reward.is_finite() {
        Ok(())
    } else {
        Err(LearnError::OutOfRange { what: "reward", value: reward.to_string(), reason: "must be finite" })
    }
}

/// Checks the input length.
pub(crate) fn check_input_length(x: &[f64], n_inputs: usize) -> Result<()> {
    if x.len() == n_inputs {
        Ok(())
    } else {
        Err(LearnError::InputLength { expected: n_inputs, got: x.len() })
    }
}

/// Checks the input length and finiteness.
pub(crate) fn check_input(x: &[f64], n_inputs: usize) -> Result<()> {
    check_input_length(x, n_inputs)?;
    crate::coding::check_finite(x)
}

/// Serialises a checkpoint struct as pretty JSON with a trailing newline.
pub(crate) fn to_pretty_json(value: &impl Serialize) -> String {
    let mut text = serde_json::to_string_pretty(value)
        .unwrap_or_else(|e| unreachable!("a checkpoint of plain numbers always serialises: {e}"));
    text.push('\n');
    text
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

    #[test]
    fn the_trait_act_of_the_agent_is_its_greedy_winner() {
        let mut agent = Agent::new(AgentConfig::default(), 5).unwrap();
        let x = [0.2, -0.4, -1.0, -1.0, -1.0, -1.0, -0.4, 0.2];
        let d = Learner::act(&mut agent, &x).unwrap();
        assert_eq!(d.cluster, agent.winner(&x).unwrap());
        assert_eq!(d.action, Agent::act(&mut agent, &x).unwrap());
        assert_eq!(d.td_error, None);
        assert_eq!(Learner::q_row(&agent, d.cluster), agent.table().row(d.cluster));
    }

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
