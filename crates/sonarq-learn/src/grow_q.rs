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
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::agent::{Decision, FailureUpdate};
use crate::coding::{normalize_in_place, normalize_into};
use crate::config::AgentConfig;
use crate::error::{LearnError, Result};
use crate::kohonen::move_and_renormalise;
use crate::learner::{
    LEARNER_FORMAT, LEARNER_VERSION, Learner, LearnerKind, check_input_length, check_learner_header,
    check_reward, to_pretty_json,
};
use crate::qtable::QTable;
use crate::td::{learn_failure, learn_step};

/// The growth rule's parameters (`[grow]` in a run config).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GrowConfig {
    /// The most clusters the layer may grow, ≥ 1.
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
    /// Checks `max_clusters ≥ 1` and `0 < threshold ≤ 2`.
    pub fn validate(&self) -> Result<()> {
        if self.max_clusters == 0 {
            return Err(LearnError::InvalidConfig {
                field: "grow.max_clusters",
                value: self.max_clusters.to_string(),
                reason: "must be >= 1",
            });
        }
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
    /// The grown clusters' weights, row-major, `size() × L`.
    weights: Vec<f64>,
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
            && self.weights == other.weights
            && self.table == other.table
            && self.previous == other.previous
            && self.rng == other.rng
    }
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct GrowFile {
    format: String,
    version: u64,
    learner: String,
    config: AgentConfig,
    grow: GrowConfig,
    /// The grown clusters, rows of L.
    weights: Vec<Vec<f64>>,
    /// `max_clusters` rows of M (rows past the grown clusters wait for growth).
    q: Vec<Vec<f64>>,
    /// `max_clusters` rows of M.
    traces: Vec<Vec<f64>>,
    previous: Option<[usize; 2]>,
    rng: ChaCha8Rng,
}

impl GrowQ {
    /// One cluster uniform on the unit sphere, then Q uniform in [−0.1, 0.1] for all
    /// `max_clusters`, from `ChaCha8Rng::seed_from_u64(seed)`. `config.n_clusters` is not used.
    pub fn new(config: AgentConfig, grow: GrowConfig, seed: u64) -> Result<Self> {
        config.validate()?;
        grow.validate()?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut first = vec![0.0; config.n_inputs];
        loop {
            for w in &mut first {
                *w = StandardNormal.sample(&mut rng);
            }
            if first.iter().map(|v| v * v).sum::<f64>() > 1e-24 {
                break;
            }
        }
        normalize_in_place(&mut first);
        let table = QTable::random(grow.max_clusters, config.n_actions, &mut rng);
        let x_hat = vec![0.0; config.n_inputs];
        Ok(Self { config, grow, weights: first, table, previous: None, rng, x_hat })
    }

    /// The growth parameters.
    pub fn grow(&self) -> &GrowConfig {
        &self.grow
    }

    /// The grown clusters' weights, rows of L.
    pub fn weights(&self) -> Vec<Vec<f64>> {
        self.weights.chunks(self.config.n_inputs).map(<[f64]>::to_vec).collect()
    }

    /// The Q-table and traces (`max_clusters` rows).
    pub fn table(&self) -> &QTable {
        &self.table
    }

    fn load_input(&mut self, x: &[f64]) -> Result<()> {
        check_input_length(x, self.config.n_inputs)?;
        normalize_into(x, &mut self.x_hat)
    }

    /// Eq. 7 over the grown clusters: (index, distance), ties to the lowest index.
    fn winner(&self) -> (usize, f64) {
        let mut best = (0, f64::INFINITY);
        for (j, w) in self.weights.chunks(self.config.n_inputs).enumerate() {
            let d2: f64 = w.iter().zip(&self.x_hat).map(|(a, b)| (a - b) * (a - b)).sum();
            if d2 < best.1 {
                best = (j, d2);
            }
        }
        (best.0, best.1.sqrt())
    }

    /// The winner, after growing a cluster at x̂ if x̂ is farther than the threshold from all.
    fn winner_or_grow(&mut self) -> usize {
        let (k, d) = self.winner();
        let has_direction = self.x_hat.iter().any(|&v| v != 0.0);
        if d > self.grow.threshold && self.size() < self.grow.max_clusters && has_direction {
            self.weights.extend_from_slice(&self.x_hat);
            self.size() - 1
        } else {
            k
        }
    }

    /// Eq. 8 with renormalisation (a zero result keeps the old row).
    fn update_weights(&mut self, k: usize) {
        let l = self.config.n_inputs;
        let eta = self.config.eta;
        move_and_renormalise(&mut self.weights[k * l..(k + 1) * l], &self.x_hat, eta);
    }

    /// Parses a checkpoint written by [`Learner::checkpoint_json`]; `path` only labels errors.
    pub fn from_checkpoint_json(text: &str, path: &Path) -> Result<Self> {
        let bad = |reason: String| LearnError::Checkpoint { path: path.to_owned(), reason };
        let value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| bad(format!("not valid JSON ({e})")))?;
        check_learner_header(&value, LearnerKind::Grow, path)?;
        let file: GrowFile = serde_json::from_value(value).map_err(|e| bad(e.to_string()))?;
        let in_file = |e: LearnError| bad(e.to_string());
        file.config.validate().map_err(in_file)?;
        file.grow.validate().map_err(in_file)?;
        let (l, n) = (file.config.n_inputs, file.weights.len());
        if n == 0 || n > file.grow.max_clusters {
            return Err(bad(format!("`weights` has {n} rows, expected 1 to {}", file.grow.max_clusters)));
        }
        if file.weights.iter().flatten().any(|v| !v.is_finite()) || file.weights.iter().any(|r| r.len() != l)
        {
            return Err(bad(format!("`weights` rows must hold {l} finite numbers")));
        }
        let mut table = QTable::zeros(file.grow.max_clusters, file.config.n_actions);
        table.set_q_rows(&file.q).map_err(in_file)?;
        table.set_trace_rows(&file.traces).map_err(in_file)?;
        let previous = match file.previous {
            Some([k, a]) if k < n && a < file.config.n_actions => Some((k, a)),
            Some([k, a]) => return Err(bad(format!("`previous` = [{k}, {a}] is out of range"))),
            None => None,
        };
        let x_hat = vec![0.0; l];
        Ok(Self {
            config: file.config,
            grow: file.grow,
            weights: file.weights.concat(),
            table,
            previous,
            rng: file.rng,
            x_hat,
        })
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
        self.weights.len() / self.config.n_inputs
    }

    fn step(&mut self, x: &[f64], reward: f64) -> Result<Decision> {
        self.load_input(x)?;
        check_reward(reward)?;
        let k = self.winner_or_grow();
        let c = &self.config;
        let (action, td_error) = learn_step(&mut self.table, k, self.previous, reward, c, &mut self.rng);
        self.update_weights(k);
        self.previous = Some((k, action));
        Ok(Decision { action, cluster: k, td_error })
    }

    fn fail(&mut self, x: &[f64], reward: f64) -> Result<FailureUpdate> {
        self.load_input(x)?;
        check_reward(reward)?;
        let k = self.winner_or_grow();
        let c = &self.config;
        let td_error = learn_failure(&mut self.table, k, self.previous, reward, c);
        self.update_weights(k);
        self.reset_traces();
        Ok(FailureUpdate { cluster: k, td_error })
    }

    fn reset_traces(&mut self) {
        self.table.clear_traces();
        self.previous = None;
    }

    fn act(&mut self, x: &[f64]) -> Result<Decision> {
        self.load_input(x)?;
        let (cluster, _) = self.winner();
        Ok(Decision { action: self.table.greedy(cluster), cluster, td_error: None })
    }

    fn q_row(&self, state: usize) -> &[f64] {
        self.table.row(state)
    }

    fn checkpoint_json(&self) -> String {
        to_pretty_json(&GrowFile {
            format: LEARNER_FORMAT.to_owned(),
            version: LEARNER_VERSION,
            learner: LearnerKind::Grow.name().to_owned(),
            config: self.config.clone(),
            grow: self.grow,
            weights: self.weights(),
            q: self.table.q_rows(),
            traces: self.table.trace_rows(),
            previous: self.previous.map(|(k, a)| [k, a]),
            rng: self.rng.clone(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tiny(threshold: f64, max_clusters: usize) -> GrowQ {
        let config = AgentConfig { n_inputs: 2, n_actions: 2, eta: 0.5, ..AgentConfig::default() };
        let mut g = GrowQ::new(config, GrowConfig { max_clusters, threshold }, 0).unwrap();
        g.weights = vec![1.0, 0.0];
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
        let bad = GrowConfig { threshold: 0.0, ..GrowConfig::default() };
        assert!(bad.validate().unwrap_err().to_string().contains("grow.threshold"));
        let bad = GrowConfig { max_clusters: 0, ..GrowConfig::default() };
        assert!(bad.validate().unwrap_err().to_string().contains("grow.max_clusters"));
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
