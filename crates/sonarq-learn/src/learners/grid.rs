//! Tabular Q(λ) over a uniform grid of the coded inputs: the paper's learner without the
//! Kohonen layer, so that what clustering buys can be measured.
//!
//! Each coded input `x_i ∈ [−1, 1]` falls into one of `bins` equal bins; the cell index is the
//! mixed-radix number of the L bin indices (sonar 0 the least significant digit), so 3 bins over
//! 8 sonars give 3⁸ = 6561 states. The Q-table, its replacing traces, the policies and the update
//! order are exactly [`Agent`](crate::Agent)'s (DESIGN.md `step`/`fail`), minus the Kohonen update.

use std::path::Path;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::checkpoint::{self, Checkpointed, checked_previous};
use crate::coding::{uniform_bin, uniform_cell};
use crate::config::AgentConfig;
use crate::error::{LearnError, Result};
use crate::input::{check_input, check_reward};
use crate::learner::{Decision, FailureUpdate, Learner, LearnerKind};
use crate::limits::{MAX_GRID_CELLS, PAIR_BYTES, product, within_budget};
use crate::matrix::{Rows, RowsOf};
use crate::qtable::QTable;
use crate::td::{learn_failure, learn_step};

/// The grid's parameters (`[grid]` in a run config).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GridConfig {
    /// Equal bins per coded input over `[−1, 1]`, ≥ 1.
    pub bins: usize,
}

impl Default for GridConfig {
    fn default() -> Self {
        Self { bins: 3 }
    }
}

impl GridConfig {
    /// Checks `bins ≥ 1`, that the `bins^L` cells are at most [`MAX_GRID_CELLS`] and that their
    /// Q and traces fit [`MAX_TABLE_BYTES`](crate::limits::MAX_TABLE_BYTES) (L and M from
    /// `agent`). Nothing is allocated.
    pub fn validate(&self, agent: &AgentConfig) -> Result<()> {
        let (bins, l, m) = (self.bins, agent.n_inputs, agent.n_actions);
        if bins == 0 {
            return Err(LearnError::InvalidConfig {
                field: "grid.bins",
                value: bins.to_string(),
                reason: "must be >= 1",
            });
        }
        let Some(cells) = self.cells(l).filter(|&c| c <= MAX_GRID_CELLS) else {
            let cells = self.cells(l).map_or_else(|| format!("more than {}", usize::MAX), |c| c.to_string());
            return Err(LearnError::TooLarge {
                field: "grid.bins",
                value: bins,
                limit: max_bins(l),
                need: format!(
                    "`agent.n_inputs` = {l}: {bins}^{l} = {cells} cells, over the limit of {MAX_GRID_CELLS}"
                ),
            });
        };
        within_budget("the grid learner's tables", product(cells, m, PAIR_BYTES), || {
            format!("`grid.bins`^`agent.n_inputs` = {bins}^{l} = {cells} cells × `agent.n_actions` = {m}")
        })
    }

    /// `bins^n_inputs`, or `None` on overflow.
    pub fn cells(&self, n_inputs: usize) -> Option<usize> {
        u32::try_from(n_inputs).ok().and_then(|n| self.bins.checked_pow(n))
    }

    /// The bin of one coded input: `floor((clip(x, −1, 1) + 1) / 2 · bins)`, the top edge in the
    /// last bin.
    pub fn bin(&self, x: f64) -> usize {
        uniform_bin(x, self.bins)
    }

    /// The cell of a coded input vector: `Σ_i bin(x_i) · bins^i`.
    pub fn cell(&self, x: &[f64]) -> usize {
        uniform_cell(x, self.bins)
    }
}

/// The most bins per input whose `bins^n_inputs` cells are at most [`MAX_GRID_CELLS`] (1 when
/// even 2 bins are too many).
fn max_bins(n_inputs: usize) -> usize {
    let fits = |b: usize| {
        u32::try_from(n_inputs).ok().and_then(|n| b.checked_pow(n)).is_some_and(|c| c <= MAX_GRID_CELLS)
    };
    // Binary search for the last `b` that fits, in [1, MAX_GRID_CELLS] (1 always fits).
    let (mut lo, mut hi) = (1, MAX_GRID_CELLS);
    while lo < hi {
        let mid = lo + (hi - lo).div_ceil(2);
        if fits(mid) { lo = mid } else { hi = mid - 1 }
    }
    lo
}

/// Tabular Q(λ) with replacing traces over a uniform grid of the coded inputs.
///
/// # Example
/// ```
/// use sonarq_learn::{AgentConfig, GridConfig, GridQ, Learner};
/// let mut grid = GridQ::new(AgentConfig::default(), GridConfig { bins: 3 }, 7).unwrap();
/// let x = [0.2, -0.4, -1.0, -1.0, -1.0, -1.0, -0.4, 0.2];
/// let d = grid.step(&x, 0.0).unwrap();
/// assert!(d.action < 3 && d.cluster < 6561);
/// grid.fail(&x, -1.0).unwrap();
/// ```
#[derive(Debug, Clone)]
pub struct GridQ {
    config: AgentConfig,
    grid: GridConfig,
    table: QTable,
    previous: Option<(usize, usize)>,
    rng: ChaCha8Rng,
}

/// Equal when config, grid, Q, traces, previous step and RNG are equal.
impl PartialEq for GridQ {
    fn eq(&self, other: &Self) -> bool {
        self.config == other.config
            && self.grid == other.grid
            && self.table == other.table
            && self.previous == other.previous
            && self.rng == other.rng
    }
}

impl GridQ {
    /// A fresh learner: Q uniform in [−0.1, 0.1] from `ChaCha8Rng::seed_from_u64(seed)`, as the
    /// Kohonen agent's table. `config.n_clusters` and `config.eta` are not used.
    pub fn new(config: AgentConfig, grid: GridConfig, seed: u64) -> Result<Self> {
        config.validate()?;
        grid.validate(&config)?;
        let cells = grid.cells(config.n_inputs).unwrap_or(0);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let table = QTable::random(cells, config.n_actions, &mut rng)?;
        Ok(Self { config, grid, table, previous: None, rng })
    }

    /// The grid parameters.
    pub fn grid(&self) -> &GridConfig {
        &self.grid
    }

    /// The Q-table and traces, one row per cell.
    pub fn table(&self) -> &QTable {
        &self.table
    }

    /// The previous (cell, action) of the current trial.
    pub fn previous(&self) -> Option<(usize, usize)> {
        self.previous
    }

    /// The cell of `x`, without learning.
    pub fn cell(&self, x: &[f64]) -> Result<usize> {
        check_input(x, self.config.n_inputs)?;
        Ok(self.grid.cell(x))
    }

    /// Parses a checkpoint written by [`Learner::checkpoint_json`]; `path` only labels errors.
    pub fn from_checkpoint_json(text: &str, path: &Path) -> Result<Self> {
        checkpoint::from_json(text, path)
    }
}

/// The body of a grid checkpoint (after the header); matrices are lists of rows.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct GridBody<M> {
    config: AgentConfig,
    grid: GridConfig,
    /// `bins^L` rows of M.
    q: M,
    /// `bins^L` rows of M.
    traces: M,
    previous: Option<[usize; 2]>,
    rng: ChaCha8Rng,
}

impl Checkpointed for GridQ {
    const KIND: LearnerKind = LearnerKind::Grid;
    type Body<'a> = GridBody<RowsOf<'a>>;
    type Read = GridBody<Rows>;

    fn body(&self) -> GridBody<RowsOf<'_>> {
        let m = self.config.n_actions;
        GridBody {
            config: self.config.clone(),
            grid: self.grid,
            q: RowsOf { data: self.table.q_flat(), n_cols: m },
            traces: RowsOf { data: self.table.traces_flat(), n_cols: m },
            previous: self.previous.map(|(k, a)| [k, a]),
            rng: self.rng.clone(),
        }
    }

    fn from_body(body: GridBody<Rows>) -> Result<Self> {
        body.config.validate()?;
        body.grid.validate(&body.config)?;
        let (cells, m) = (body.grid.cells(body.config.n_inputs).unwrap_or(0), body.config.n_actions);
        let q = body.q.checked("q", (cells, m))?;
        let traces = body.traces.checked("traces", (cells, m))?;
        let previous = checked_previous(body.previous, cells, m)?;
        let table = QTable::from_flat(cells, m, q, traces)?;
        Ok(Self { config: body.config, grid: body.grid, table, previous, rng: body.rng })
    }
}

impl Learner for GridQ {
    fn kind(&self) -> LearnerKind {
        LearnerKind::Grid
    }

    fn agent_config(&self) -> &AgentConfig {
        &self.config
    }

    fn size(&self) -> usize {
        self.table.n_clusters()
    }

    /// The Kohonen agent's step with the grid cell as the state: select, TD update with the
    /// previous traces, decay (or Watkins's cut), mark.
    fn step(&mut self, x: &[f64], reward: f64) -> Result<Decision> {
        check_input(x, self.config.n_inputs)?;
        check_reward(reward)?;
        let c = &self.config;
        let k = self.grid.cell(x);
        let (action, td_error) = learn_step(&mut self.table, k, self.previous, reward, c, &mut self.rng);
        self.previous = Some((k, action));
        Ok(Decision { action, cluster: k, td_error })
    }

    fn fail(&mut self, x: &[f64], reward: f64) -> Result<FailureUpdate> {
        check_input(x, self.config.n_inputs)?;
        check_reward(reward)?;
        let c = &self.config;
        let k = self.grid.cell(x);
        let td_error = learn_failure(&mut self.table, k, self.previous, reward, c);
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
        let cluster = self.cell(x)?;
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

    #[test]
    fn bins_split_minus_one_to_one_evenly_and_clip() {
        let g = GridConfig { bins: 3 };
        // edges at −1/3 and +1/3
        let got: Vec<usize> =
            [-5.0, -1.0, -0.34, -0.33, 0.0, 0.33, 0.34, 1.0, 9.0].map(|x| g.bin(x)).to_vec();
        assert_eq!(got, vec![0, 0, 0, 1, 1, 1, 2, 2, 2]);
        assert_eq!(GridConfig { bins: 1 }.bin(0.7), 0);
    }

    #[test]
    fn the_cell_is_the_mixed_radix_number_of_the_bins_sonar_0_least_significant() {
        let g = GridConfig { bins: 3 };
        assert_eq!(g.cell(&[-1.0, -1.0, -1.0]), 0);
        assert_eq!(g.cell(&[1.0, -1.0, -1.0]), 2);
        assert_eq!(g.cell(&[-1.0, 0.0, -1.0]), 3);
        assert_eq!(g.cell(&[0.0, 0.0, 1.0]), 1 + 3 + 2 * 9);
        assert_eq!(g.cell(&[1.0; 8]), 6560);
    }

    #[test]
    fn validation_names_the_field_the_value_and_the_limit() {
        let agent = AgentConfig::default();
        assert!(GridConfig { bins: 0 }.validate(&agent).unwrap_err().to_string().contains("grid.bins"));
        let msg = GridConfig { bins: 10 }.validate(&agent).unwrap_err().to_string();
        assert!(
            msg.contains("`grid.bins` = 10 exceeds the limit of 6") && msg.contains("100000000 cells"),
            "{msg}"
        );
        GridConfig { bins: 6 }.validate(&agent).expect("6^8 = 1.7 M cells is fine");
        let many = AgentConfig { n_actions: 200, ..AgentConfig::default() };
        let msg = GridConfig { bins: 6 }.validate(&many).unwrap_err().to_string();
        assert!(msg.contains("1679616 cells × `agent.n_actions` = 200") && msg.contains("budget"), "{msg}");
    }

    #[test]
    fn the_bin_limit_is_the_largest_that_fits() {
        assert_eq!(max_bins(1), MAX_GRID_CELLS);
        assert_eq!(max_bins(2), 2048);
        assert_eq!(max_bins(8), 6);
        assert_eq!((max_bins(22), max_bins(23), max_bins(usize::MAX)), (2, 1, 1));
    }

    #[test]
    fn step_follows_the_agents_order_by_hand() {
        let config =
            AgentConfig { n_inputs: 1, n_actions: 2, alpha: 0.5, gamma: 0.5, lam: 0.5, ..Default::default() };
        let mut g = GridQ::new(config, GridConfig { bins: 2 }, 0).unwrap();
        g.table.set_q_rows(&[vec![0.0, 1.0], vec![2.0, 0.0]]).unwrap();
        let d = g.step(&[-0.5], 0.0).unwrap(); // cell 0, greedy action 1
        assert_eq!((d.cluster, d.action, d.td_error), (0, 1, None));
        let d = g.step(&[0.5], 1.0).unwrap(); // cell 1, action 0; δ = 1 + 0.5·2 − 1 = 1
        assert_eq!((d.cluster, d.action, d.td_error), (1, 0, Some(1.0)));
        assert_eq!(g.table.q_rows(), vec![vec![0.0, 1.5], vec![2.0, 0.0]]);
        assert_eq!(g.table.trace_rows(), vec![vec![0.0, 0.5], vec![1.0, 0.0]]);
        let f = g.fail(&[0.5], -1.0).unwrap(); // δ = −1 − 2 = −3; Q += 0.5·(−3)·e
        assert_eq!(f.td_error, Some(-3.0));
        assert_eq!(g.table.q_rows(), vec![vec![0.0, 0.75], vec![0.5, 0.0]]);
        assert_eq!(g.table.active_traces(), 0);
        assert_eq!(g.previous(), None);
    }

    #[test]
    fn checkpoints_round_trip_and_check_the_tag() {
        let mut g = GridQ::new(AgentConfig::default(), GridConfig { bins: 2 }, 9).unwrap();
        g.step(&[0.3; 8], 0.0).unwrap();
        let text = g.checkpoint_json();
        let back = GridQ::from_checkpoint_json(&text, Path::new("g.json")).unwrap();
        assert_eq!(back, g);
        let wrong = text.replace("\"grid\",", "\"linear\",");
        assert!(GridQ::from_checkpoint_json(&wrong, Path::new("g.json")).is_err());
        let v2 = text.replace("\"version\": 1", "\"version\": 2");
        let err = GridQ::from_checkpoint_json(&v2, Path::new("g.json")).unwrap_err().to_string();
        assert!(err.contains("version 2"), "{err}");
    }
}
