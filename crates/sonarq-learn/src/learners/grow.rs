//! A Kohonen agent with an adaptive number of clusters, one of the paper's named future
//! directions: it starts with one cluster and grows a new one, placed at the input, whenever an
//! input is farther than `threshold` from every cluster, up to `max_clusters`.
//!
//! Everything else is [`Agent`](crate::Agent)'s: eq. 7's winner (ties to the lowest index) over
//! the clusters grown so far, the Q-table with replacing traces and DESIGN.md's update order, and
//! eq. 8's update of the winner with renormalisation. A grown cluster's Q row is the one drawn for
//! it at the start (uniform in [−0.1, 0.1], like every Q entry of the paper's agent).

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
use crate::limits::{MAX_CLUSTERS, PAIR_BYTES, at_most, bytes_text, kohonen_bytes, product, within_budget};
use crate::matrix::{Rows, RowsOf};
use crate::qtable::QTable;
use crate::td::{learn_failure, learn_step};

/// The growth rule's parameters (`[grow]` in a run config).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GrowConfig {
    /// The most clusters the layer may grow, from 1 to [`MAX_CLUSTERS`].
    pub max_clusters: usize,
    /// Grow a cluster when the normalised input is farther than this from every cluster
    /// (Euclidean distance between unit vectors, in (0, 2]).
    pub threshold: f64,
}

impl Default for GrowConfig {
    fn default() -> Self {
        Self { max_clusters: 60, threshold: 0.3 }
    }
}

impl GrowConfig {
    /// Checks `1 ≤ max_clusters ≤` [`MAX_CLUSTERS`], `0 < threshold ≤ 2`, and that the tables of
    /// `max_clusters` clusters fit [`MAX_TABLE_BYTES`](crate::limits::MAX_TABLE_BYTES) (L and M
    /// from `agent`). Nothing is allocated.
    pub fn validate(&self, agent: &AgentConfig) -> Result<()> {
        let (n, l, m) = (self.max_clusters, agent.n_inputs, agent.n_actions);
        if n == 0 {
            return Err(LearnError::InvalidConfig {
                field: "grow.max_clusters",
                value: n.to_string(),
                reason: "must be >= 1",
            });
        }
        at_most("grow.max_clusters", n, MAX_CLUSTERS, || {
            format!("Q and traces would need {}", bytes_text(product(n, m, PAIR_BYTES)))
        })?;
        within_budget("the grow learner's tables", kohonen_bytes(n, l, m), || {
            format!(
                "`grow.max_clusters` = {n} × (`agent.n_inputs` = {l} weights + `agent.n_actions` = {m} actions)"
            )
        })?;
        if !(self.threshold > 0.0 && self.threshold <= 2.0) {
            return Err(LearnError::InvalidConfig {
                field: "grow.threshold",
                value: self.threshold.to_string(),
                reason: "must be in (0, 2]",
            });
        }
        Ok(())
    }
}

/// A growing Kohonen layer feeding a Q-table with replacing traces.
///
/// # Example
/// ```
/// use sonarq_learn::{AgentConfig, GrowConfig, GrowQ, Learner};
/// let mut agent = GrowQ::new(AgentConfig::default(), GrowConfig::default(), 7).unwrap();
/// assert_eq!(agent.size(), 1);
/// agent.step(&[0.2, -0.4, -1.0, -1.0, -1.0, -1.0, -0.4, 0.2], 0.0).unwrap();
/// agent.step(&[1.0, 1.0, 1.0, 1.0, -1.0, -1.0, -1.0, -1.0], 0.0).unwrap();
/// assert!(agent.size() >= 2);
/// ```
#[derive(Debug, Clone)]
pub struct GrowQ {
    config: AgentConfig,
    grow: GrowConfig,
    /// The clusters grown so far, in the Kohonen layer's storage and screen.
    layer: KohonenLayer,
    table: QTable,
    previous: Option<(usize, usize)>,
    rng: ChaCha8Rng,
    x_hat: Vec<f64>,
}

/// Equal when config, weights, Q, traces, previous step and RNG are equal.
impl PartialEq for GrowQ {
    fn eq(&self, other: &Self) -> bool {
        self.config == other.config
            && self.grow == other.grow
            && self.layer == other.layer
            && self.table == other.table
            && self.previous == other.previous
            && self.rng == other.rng
    }
}

impl GrowQ {
    /// One cluster uniform on the unit sphere, then Q uniform in [−0.1, 0.1] for all
    /// `max_clusters`, from `ChaCha8Rng::seed_from_u64(seed)`. `config.n_clusters` is not used.
    pub fn new(config: AgentConfig, grow: GrowConfig, seed: u64) -> Result<Self> {
        config.validate()?;
        grow.validate(&config)?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let layer = KohonenLayer::random(1, config.n_inputs, &mut rng)?;
        let table = QTable::random(grow.max_clusters, config.n_actions, &mut rng)?;
        let x_hat = vec![0.0; config.n_inputs];
        Ok(Self { config, grow, layer, table, previous: None, rng, x_hat })
    }

    /// The growth parameters.
    pub fn grow(&self) -> &GrowConfig {
        &self.grow
    }

    /// The grown clusters' weights, rows of L.
    pub fn weights(&self) -> Vec<Vec<f64>> {
        self.layer.rows()
    }

    /// The Kohonen layer of the clusters grown so far.
    pub fn layer(&self) -> &KohonenLayer {
        &self.layer
    }

    /// The Q-table and traces (`max_clusters` rows).
    pub fn table(&self) -> &QTable {
        &self.table
    }

    /// The previous (cluster, action) of the current trial, if any.
    pub fn previous(&self) -> Option<(usize, usize)> {
        self.previous
    }

    fn load_input(&mut self, x: &[f64]) -> Result<()> {
        check_length(x, self.config.n_inputs)?;
        normalize_into(x, &mut self.x_hat)
    }

    /// The winner, after growing a cluster at x̂ if x̂ is farther than the threshold from all
    /// (eq. 7 over the grown clusters, through the layer's screened search, ties to the lowest
    /// index).
    fn winner_or_grow(&mut self) -> usize {
        let k = self.layer.winner(&self.x_hat);
        let d = self.layer.squared_distance(k, &self.x_hat).sqrt();
        let has_direction = self.x_hat.iter().any(|&v| v != 0.0);
        if d > self.grow.threshold && self.size() < self.grow.max_clusters && has_direction {
            self.layer.push(&self.x_hat);
            self.size() - 1
        } else {
            k
        }
    }

    /// Parses a checkpoint written by [`Learner::checkpoint_json`]; `path` only labels errors.
    pub fn from_checkpoint_json(text: &str, path: &Path) -> Result<Self> {
        checkpoint::from_json(text, path)
    }
}

/// The body of a grow checkpoint (after the header); matrices are lists of rows.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct GrowBody<M> {
    config: AgentConfig,
    grow: GrowConfig,
    /// The grown clusters, rows of L.
    weights: M,
    /// `max_clusters` rows of M (rows past the grown clusters wait for growth).
    q: M,
    /// `max_clusters` rows of M.
    traces: M,
    previous: Option<[usize; 2]>,
    rng: ChaCha8Rng,
}

impl Checkpointed for GrowQ {
    const KIND: LearnerKind = LearnerKind::Grow;
    type Body<'a> = GrowBody<RowsOf<'a>>;
    type Read = GrowBody<Rows>;

    fn body(&self) -> GrowBody<RowsOf<'_>> {
        let (l, m) = (self.config.n_inputs, self.config.n_actions);
        GrowBody {
            config: self.config.clone(),
            grow: self.grow,
            weights: RowsOf { data: self.layer.flat(), n_cols: l },
            q: RowsOf { data: self.table.q_flat(), n_cols: m },
            traces: RowsOf { data: self.table.traces_flat(), n_cols: m },
            previous: self.previous.map(|(k, a)| [k, a]),
            rng: self.rng.clone(),
        }
    }

    fn from_body(body: GrowBody<Rows>) -> Result<Self> {
        body.config.validate()?;
        body.grow.validate(&body.config)?;
        let (l, m, max) = (body.config.n_inputs, body.config.n_actions, body.grow.max_clusters);
        let n = body.weights.n_rows();
        if n == 0 || n > max {
            return Err(LearnError::OutOfRange {
                what: "weights",
                value: format!("{n} rows"),
                reason: "must hold 1 to `grow.max_clusters` rows",
            });
        }
        let weights = body.weights.checked("weights", (n, l))?;
        let q = body.q.checked("q", (max, m))?;
        let traces = body.traces.checked("traces", (max, m))?;
        let previous = checked_previous(body.previous, n, m)?;
        let table = QTable::from_flat(max, m, q, traces)?;
        let x_hat = vec![0.0; l];
        let layer = KohonenLayer::from_flat(weights, l);
        Ok(Self { config: body.config, grow: body.grow, layer, table, previous, rng: body.rng, x_hat })
    }
}

impl Learner for GrowQ {
    fn kind(&self) -> LearnerKind {
        LearnerKind::Grow
    }

    fn agent_config(&self) -> &AgentConfig {
        &self.config
    }

    /// The clusters grown so far.
    fn size(&self) -> usize {
        self.layer.n_clusters()
    }

    fn step(&mut self, x: &[f64], reward: f64) -> Result<Decision> {
        self.load_input(x)?;
        check_reward(reward)?;
        let k = self.winner_or_grow();
        let c = &self.config;
        let (action, td_error) = learn_step(&mut self.table, k, self.previous, reward, c, &mut self.rng);
        self.layer.update(k, &self.x_hat, c.eta);
        self.previous = Some((k, action));
        Ok(Decision { action, cluster: k, td_error })
    }

    fn fail(&mut self, x: &[f64], reward: f64) -> Result<FailureUpdate> {
        self.load_input(x)?;
        check_reward(reward)?;
        let k = self.winner_or_grow();
        let c = &self.config;
        let td_error = learn_failure(&mut self.table, k, self.previous, reward, c);
        self.layer.update(k, &self.x_hat, c.eta);
        self.reset_traces();
        Ok(FailureUpdate { cluster: k, td_error })
    }

    fn reset_traces(&mut self) {
        self.table.clear_traces();
        self.previous = None;
    }

    fn set_epsilon(&mut self, epsilon: f64) {
        self.config.set_epsilon(epsilon);
    }

    fn act(&mut self, x: &[f64]) -> Result<Decision> {
        self.load_input(x)?;
        let cluster = self.layer.winner(&self.x_hat);
        Ok(Decision { action: self.table.greedy(cluster), cluster, td_error: None })
    }

    fn q_row(&self, state: usize) -> &[f64] {
        self.table.row(state)
    }

    fn checkpoint_json_with(&self, context: Option<&serde_json::Value>) -> String {
        checkpoint::to_json(self, context)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tiny(threshold: f64, max_clusters: usize) -> GrowQ {
        let config = AgentConfig { n_inputs: 2, n_actions: 2, eta: 0.5, ..AgentConfig::default() };
        let mut g = GrowQ::new(config, GrowConfig { max_clusters, threshold }, 0).unwrap();
        g.layer = KohonenLayer::from_rows(&[vec![1.0, 0.0]], 2).unwrap();
        g
    }

    #[test]
    fn a_far_input_grows_a_cluster_at_itself_and_a_near_one_does_not() {
        let mut g = tiny(0.5, 3);
        // [0, 1] is √2 from [1, 0]: grow cluster 1 at [0, 1], then move it toward the input (no-op)
        let d = g.step(&[0.0, 1.0], 0.0).unwrap();
        assert_eq!((d.cluster, g.size()), (1, 2));
        assert_eq!(g.weights(), vec![vec![1.0, 0.0], vec![0.0, 1.0]]);
        // x̂ = [0.8, 0.6] is 0.63 from [1, 0] and 0.89 from [0, 1]: grows cluster 2
        assert_eq!(g.step(&[0.8, 0.6], 0.0).unwrap().cluster, 2);
        // at max_clusters, the nearest wins and moves by eta: [1, 0] + 0.5·([0.6, −0.8] − [1, 0])
        let d = g.step(&[0.6, -0.8], 0.0).unwrap();
        assert_eq!((d.cluster, g.size()), (0, 3));
        let w = &g.weights()[0];
        let (a, b) = (0.8_f64, -0.4_f64);
        let n = (a * a + b * b).sqrt();
        assert!((w[0] - a / n).abs() < 1e-12 && (w[1] - b / n).abs() < 1e-12, "{w:?}");
    }

    #[test]
    fn act_never_grows_and_validation_names_the_field() {
        let mut g = tiny(0.1, 5);
        assert_eq!(g.act(&[0.0, 1.0]).unwrap().cluster, 0);
        assert_eq!(g.size(), 1);
        let agent = AgentConfig::default();
        let bad = GrowConfig { threshold: 0.0, ..GrowConfig::default() };
        assert!(bad.validate(&agent).unwrap_err().to_string().contains("grow.threshold"));
        let bad = GrowConfig { max_clusters: 0, ..GrowConfig::default() };
        assert!(bad.validate(&agent).unwrap_err().to_string().contains("grow.max_clusters"));
        let bad = GrowConfig { max_clusters: MAX_CLUSTERS + 1, ..GrowConfig::default() };
        let msg = bad.validate(&agent).unwrap_err().to_string();
        assert!(msg.contains("`grow.max_clusters` = 1000001 exceeds the limit of 1000000"), "{msg}");
    }

    #[test]
    fn checkpoints_round_trip_after_growth() {
        let mut g = GrowQ::new(AgentConfig::default(), GrowConfig::default(), 3).unwrap();
        for i in 0..20 {
            let v = f64::from(i) / 10.0 - 1.0;
            g.step(&[v, -v, 0.3, 1.0, -1.0, v, 0.0, 0.5], 0.0).unwrap();
        }
        assert!(g.size() > 1);
        let back = GrowQ::from_checkpoint_json(&g.checkpoint_json(), Path::new("g")).unwrap();
        assert_eq!(back, g);
    }
}
