//! The paper's learning agent: DESIGN.md's `step`, `fail`, `reset_traces`, `act` and `winner`,
//! and its checkpoint body.

use std::path::Path;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::checkpoint::{self, Checkpointed, checked_previous};
use crate::coding::normalize_into;
use crate::config::AgentConfig;
use crate::error::{LearnError, Result};
use crate::input::{check_length, check_reward};
use crate::kohonen::KohonenLayer;
use crate::learner::{Decision, FailureUpdate, Learner, LearnerKind};
use crate::matrix::{Rows, RowsOf};
use crate::qtable::QTable;
use crate::td::{learn_failure, learn_step};

/// A Kohonen winner-take-all layer feeding a Q-table with replacing traces.
///
/// # Example
/// ```
/// use sonarq_learn::{Agent, AgentConfig};
/// let mut agent = Agent::new(AgentConfig::default(), 42).unwrap();
/// let x = [0.2, -0.4, -1.0, -1.0, -1.0, -1.0, -0.4, 0.2];
/// let first = agent.step(&x, 0.0).unwrap();
/// assert!(first.action < 3 && first.td_error.is_none());
/// agent.fail(&x, -1.0).unwrap();
/// ```
#[derive(Debug, Clone)]
pub struct Agent {
    config: AgentConfig,
    layer: KohonenLayer,
    table: QTable,
    previous: Option<(usize, usize)>,
    rng: ChaCha8Rng,
    /// Scratch buffer for the normalised input; not part of the agent's state.
    x_hat: Vec<f64>,
}

/// Equal when every piece of learning state (config, weights, Q, traces, previous, RNG) is equal.
impl PartialEq for Agent {
    fn eq(&self, other: &Self) -> bool {
        self.config == other.config
            && self.layer == other.layer
            && self.table == other.table
            && self.previous == other.previous
            && self.rng == other.rng
    }
}

impl Agent {
    /// A fresh agent: weights uniform on the unit sphere, then Q uniform in [−0.1, 0.1], both from
    /// `ChaCha8Rng::seed_from_u64(seed)`; the same seed gives a bit-identical agent.
    pub fn new(config: AgentConfig, seed: u64) -> Result<Self> {
        config.validate()?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let layer = KohonenLayer::random(config.n_clusters, config.n_inputs, &mut rng)?;
        let table = QTable::random(config.n_clusters, config.n_actions, &mut rng)?;
        Ok(Self::from_parts(config, layer, table, None, rng))
    }

    /// Assembles an agent from validated parts.
    fn from_parts(
        config: AgentConfig,
        layer: KohonenLayer,
        table: QTable,
        previous: Option<(usize, usize)>,
        rng: ChaCha8Rng,
    ) -> Self {
        let x_hat = vec![0.0; config.n_inputs];
        Self { config, layer, table, previous, rng, x_hat }
    }

    /// Copies `x` into the scratch buffer, normalised; errors on a wrong length or non-finite value.
    fn load_input(&mut self, x: &[f64]) -> Result<()> {
        check_length(x, self.config.n_inputs)?;
        normalize_into(x, &mut self.x_hat)
    }

    /// One learning step with coded input `x` and the reward `r` of the previous action.
    ///
    /// In DESIGN.md's order: (1) winner k of x̂; (2) action a (greedy or the configured policy);
    /// (3) if a previous (k′, a′) exists, `δ = r + γ·max Q[k] − Q[k′, a′]`, `Q += α·δ·e`;
    /// (4) `e ← λ·e` (or `e ← 0` on a non-greedy action with Watkins's cut), `e[k, a] ← 1`;
    /// (5) Kohonen update of `w_k`; (6) previous ← (k, a).
    pub fn step(&mut self, x: &[f64], reward: f64) -> Result<Decision> {
        self.load_input(x)?;
        check_reward(reward)?;
        let c = &self.config;
        let k = self.layer.winner(&self.x_hat);
        let (action, td_error) = learn_step(&mut self.table, k, self.previous, reward, c, &mut self.rng);
        self.layer.update(k, &self.x_hat, c.eta);
        self.previous = Some((k, action));
        Ok(Decision { action, cluster: k, td_error })
    }

    /// The failure step (bumper or danger zone), reward `r` (−1 in the paper).
    ///
    /// (1) winner k of x̂; (2) if a previous (k′, a′) exists, `δ = r − Q[k′, a′]` (terminal), or
    /// `δ = r + γ·max Q[k] − Q[k′, a′]` with `bootstrap_on_failure`; `Q += α·δ·e`; (3) Kohonen
    /// update of `w_k`; (4) `e ← 0`, previous ← none.
    pub fn fail(&mut self, x: &[f64], reward: f64) -> Result<FailureUpdate> {
        self.load_input(x)?;
        check_reward(reward)?;
        let c = &self.config;
        let k = self.layer.winner(&self.x_hat);
        let td_error = learn_failure(&mut self.table, k, self.previous, reward, c);
        self.layer.update(k, &self.x_hat, c.eta);
        self.reset_traces();
        Ok(FailureUpdate { cluster: k, td_error })
    }

    /// Ends a trial without a terminal update (e.g. a time limit): `e ← 0`, previous ← none.
    pub fn reset_traces(&mut self) {
        self.table.clear_traces();
        self.previous = None;
    }

    /// The winning cluster of `x`, without learning.
    pub fn winner(&mut self, x: &[f64]) -> Result<usize> {
        self.load_input(x)?;
        Ok(self.layer.winner(&self.x_hat))
    }

    /// The greedy action for `x`, without learning or random draws (evaluation).
    pub fn act(&mut self, x: &[f64]) -> Result<usize> {
        let k = self.winner(x)?;
        Ok(self.table.greedy(k))
    }

    /// The configuration.
    pub fn config(&self) -> &AgentConfig {
        &self.config
    }

    /// The Kohonen layer.
    pub fn layer(&self) -> &KohonenLayer {
        &self.layer
    }

    /// The Q-table and traces.
    pub fn table(&self) -> &QTable {
        &self.table
    }

    /// The previous (cluster, action) of the current trial, if any.
    pub fn previous(&self) -> Option<(usize, usize)> {
        self.previous
    }

    /// The agent's random-number generator (its state is part of a checkpoint).
    pub fn rng(&self) -> &ChaCha8Rng {
        &self.rng
    }

    /// Weights as N rows of L.
    pub fn weights(&self) -> Vec<Vec<f64>> {
        self.layer.rows()
    }

    /// Q as N rows of M.
    pub fn q(&self) -> Vec<Vec<f64>> {
        self.table.q_rows()
    }

    /// Traces as N rows of M.
    pub fn traces(&self) -> Vec<Vec<f64>> {
        self.table.trace_rows()
    }

    /// Replaces the weights (N rows of L, finite; used as given). On error nothing changes.
    pub fn set_weights(&mut self, rows: &[Vec<f64>]) -> Result<()> {
        let layer = KohonenLayer::from_rows(rows, self.config.n_inputs)?;
        if layer.n_clusters() != self.config.n_clusters {
            return Err(LearnError::Shape {
                what: "weights",
                expected: (self.config.n_clusters, self.config.n_inputs),
                got: (layer.n_clusters(), self.config.n_inputs),
            });
        }
        self.layer = layer;
        Ok(())
    }

    /// Replaces Q (N rows of M, finite). On error nothing changes.
    pub fn set_q(&mut self, rows: &[Vec<f64>]) -> Result<()> {
        self.table.set_q_rows(rows)
    }

    /// The checkpoint as JSON text (the same as [`Learner::checkpoint_json`]).
    pub fn to_checkpoint_json(&self) -> String {
        checkpoint::to_json(self, None)
    }

    /// Writes the checkpoint to `path` atomically (temp file, fsync, rename).
    pub fn save(&self, path: &Path) -> Result<()> {
        self.save_checkpoint(path)
    }

    /// Reads a checkpoint written by [`Agent::save`] (at most
    /// [`MAX_CHECKPOINT_BYTES`](crate::checkpoint::MAX_CHECKPOINT_BYTES)).
    pub fn load(path: &Path) -> Result<Self> {
        Self::from_checkpoint_json(&checkpoint::read_text(path)?, path)
    }

    /// Parses checkpoint text; `path` only labels errors. Checks the header, the config and its
    /// limits, shapes, finiteness, trace range and the previous (cluster, action), before any
    /// table is built.
    pub fn from_checkpoint_json(text: &str, path: &Path) -> Result<Self> {
        checkpoint::from_json(text, path)
    }
}

/// The body of a Kohonen checkpoint (after `format` and `version`); matrices are lists of rows.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct AgentBody<M> {
    config: AgentConfig,
    /// N rows of L.
    weights: M,
    /// N rows of M.
    q: M,
    /// N rows of M.
    traces: M,
    /// `[cluster, action]` of the trial's previous step, or null.
    previous: Option<[usize; 2]>,
    rng: ChaCha8Rng,
}

impl Checkpointed for Agent {
    const KIND: LearnerKind = LearnerKind::Kohonen;
    type Body<'a> = AgentBody<RowsOf<'a>>;
    type Read = AgentBody<Rows>;

    fn body(&self) -> AgentBody<RowsOf<'_>> {
        let (l, m) = (self.config.n_inputs, self.config.n_actions);
        AgentBody {
            config: self.config.clone(),
            weights: RowsOf { data: self.layer.flat(), n_cols: l },
            q: RowsOf { data: self.table.q_flat(), n_cols: m },
            traces: RowsOf { data: self.table.traces_flat(), n_cols: m },
            previous: self.previous.map(|(k, a)| [k, a]),
            rng: self.rng.clone(),
        }
    }

    fn from_body(body: AgentBody<Rows>) -> Result<Self> {
        body.config.validate()?;
        let (n, l, m) = (body.config.n_clusters, body.config.n_inputs, body.config.n_actions);
        let weights = body.weights.checked("weights", (n, l))?;
        let q = body.q.checked("q", (n, m))?;
        let traces = body.traces.checked("traces", (n, m))?;
        let previous = checked_previous(body.previous, n, m)?;
        let table = QTable::from_flat(n, m, q, traces)?;
        let layer = KohonenLayer::from_flat(weights, l);
        Ok(Self::from_parts(body.config, layer, table, previous, body.rng))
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

    fn set_epsilon(&mut self, epsilon: f64) {
        self.config.set_epsilon(epsilon);
    }

    fn act(&mut self, x: &[f64]) -> Result<Decision> {
        let cluster = self.winner(x)?;
        Ok(Decision { action: self.table().greedy(cluster), cluster, td_error: None })
    }

    fn q_row(&self, state: usize) -> &[f64] {
        self.table().row(state)
    }

    fn checkpoint_json_with(&self, context: Option<&serde_json::Value>) -> String {
        checkpoint::to_json(self, context)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
