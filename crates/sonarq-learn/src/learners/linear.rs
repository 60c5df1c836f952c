//! Linear Q(λ) over tile-coding features: the continuous representation the paper argues
//! against, measured on the same task.
//!
//! Features (Sutton & Barto, *Reinforcement Learning: An Introduction*, 2nd ed., 2018, §9.5.4
//! "Tile Coding"): `tilings` offset tilings of each coded input `x_i ∈ [−1, 1]` on its own
//! (`tiles` tiles of width `2/tiles`, offset by `j·width/tilings` in tiling `j`) and, with
//! `pairs`, of each adjacent pair of sonars `(x_i, x_{i+1})` in 2-D (offsets `(1, 3)·j·width/
//! tilings`, the asymmetric displacement S&B recommend). Each input activates exactly
//! `tilings · (L + pairs·(L−1))` binary features; `Q(x, a) = Σ_{i∈φ(x)} w[a, i]`.
//!
//! Learning is Watkins-style Q(λ) with linear function approximation (S&B §12.10, with the
//! binary-feature traces of §12.7): step size `α/|φ(x)|` (§9.5.4's rule for tile coding, so one
//! update moves `Q(x, a)` by `α·δ`, as one table update does), replacing (`e ← 1`) or
//! accumulating (`e ← e + 1`) traces on the active features of the action taken, and DESIGN.md's
//! order and conventions: act, then `δ = r + γ·max_a Q(x, a) − Q(x′, a′)` with the traces of the
//! previous step, `e ← λ·e` (λ is the trace decay of the paper, S&B's γλ), mark; terminal
//! `δ = r − Q(x′, a′)` on failure.

use std::path::Path;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::checkpoint::{self, Checkpointed};
use crate::coding::uniform_cell;
use crate::config::AgentConfig;
use crate::error::{LearnError, Result};
use crate::input::{check_input, check_reward};
use crate::learner::{Decision, FailureUpdate, Learner, LearnerKind};
use crate::limits::{
    MAX_FEATURES, MAX_TILES, MAX_TILINGS, PAIR_BYTES, at_most, bytes_text, product, within_budget,
};
use crate::matrix::{Rows, RowsOf};
use crate::policy::select_action;
use crate::qtable::{TRACE_FLOOR, argmax};

/// How eligibility traces of active features are set when an action is taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum TraceKind {
    /// `e ← 1` (Singh & Sutton 1996; S&B §12.7 for binary features).
    #[default]
    Replacing,
    /// `e ← e + 1` (the classic TD(λ) trace).
    Accumulating,
}

/// The tile coder's parameters (`[linear]` in a run config).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LinearConfig {
    /// Offset tilings per input (and per pair), ≥ 1.
    pub tilings: usize,
    /// Tiles per dimension over `[−1, 1]`, ≥ 1 (each tiling has one more, to cover its offset).
    pub tiles: usize,
    /// Also tile adjacent sonar pairs in 2-D.
    pub pairs: bool,
    /// Replacing or accumulating traces.
    pub traces: TraceKind,
}

impl Default for LinearConfig {
    fn default() -> Self {
        Self { tilings: 8, tiles: 4, pairs: true, traces: TraceKind::Replacing }
    }
}

/// The bins per input of the cell [`LinearQ`] reports as its state, for logs only.
const RECORDED_BINS: usize = 3;

impl LinearConfig {
    /// Checks `1 ≤ tilings ≤` [`MAX_TILINGS`], `1 ≤ tiles ≤` [`MAX_TILES`], the features per
    /// action F (at most [`MAX_FEATURES`]) and that the M × F weights and traces fit
    /// [`MAX_TABLE_BYTES`](crate::limits::MAX_TABLE_BYTES) (L and M from `agent`). Nothing is
    /// allocated.
    pub fn validate(&self, agent: &AgentConfig) -> Result<()> {
        let (l, m) = (agent.n_inputs, agent.n_actions);
        let field = |field, value: usize| {
            Err(LearnError::InvalidConfig { field, value: value.to_string(), reason: "must be >= 1" })
        };
        if self.tilings == 0 {
            return field("linear.tilings", self.tilings);
        }
        if self.tiles == 0 {
            return field("linear.tiles", self.tiles);
        }
        // The fewest features a tiling can have: one tile per input and side, side ≥ 2.
        let at_least = |n: usize| {
            format!(
                "weights and traces would need at least {}",
                bytes_text(product(n, l.saturating_mul(m), PAIR_BYTES))
            )
        };
        at_most("linear.tilings", self.tilings, MAX_TILINGS, || at_least(self.tilings.saturating_mul(2)))?;
        at_most("linear.tiles", self.tiles, MAX_TILES, || at_least(self.tiles.saturating_add(1)))?;
        let features = self.n_features_checked(l);
        let describe = || {
            format!(
                "from `linear.tilings` = {}, `linear.tiles` = {}, `linear.pairs` = {} over `agent.n_inputs` = {l}",
                self.tilings, self.tiles, self.pairs
            )
        };
        at_most("linear features per action", features.unwrap_or(usize::MAX), MAX_FEATURES, describe)?;
        let features = features.unwrap_or(usize::MAX);
        within_budget("the linear learner's tables", product(features, m, PAIR_BYTES), || {
            format!("{features} features × `agent.n_actions` = {m}")
        })
    }

    fn n_features_checked(&self, n_inputs: usize) -> Option<usize> {
        let side = self.tiles.checked_add(1)?;
        let singles = n_inputs.checked_mul(self.tilings)?.checked_mul(side)?;
        let pairs = if self.pairs {
            n_inputs.saturating_sub(1).checked_mul(self.tilings)?.checked_mul(side.checked_mul(side)?)?
        } else {
            0
        };
        singles.checked_add(pairs)
    }

    /// Features per action for `n_inputs` inputs.
    pub fn n_features(&self, n_inputs: usize) -> usize {
        self.n_features_checked(n_inputs).unwrap_or(usize::MAX)
    }

    /// Active features per input: `tilings · (L + pairs·(L − 1))` (saturating).
    pub fn n_active(&self, n_inputs: usize) -> usize {
        let pairs = if self.pairs { n_inputs.saturating_sub(1) } else { 0 };
        self.tilings.saturating_mul(n_inputs.saturating_add(pairs))
    }

    /// The tile of `x` along one dimension of tiling `j` with offset factor `displacement`.
    fn tile(&self, x: f64, j: usize, displacement: usize) -> usize {
        let width = 2.0 / self.tiles as f64;
        let offset = ((j * displacement) % self.tilings) as f64 * width / self.tilings as f64;
        let t = ((x.clamp(-1.0, 1.0) + 1.0 + offset) / width) as usize;
        t.min(self.tiles)
    }

    /// The active feature indices of coded input `x`, in a fixed order, into `out` (cleared).
    /// None for a config that fails [`validate`](Self::validate) on `x.len()` inputs.
    pub fn features_into(&self, x: &[f64], out: &mut Vec<usize>) {
        out.clear();
        let valid = (1..=MAX_TILINGS).contains(&self.tilings) && (1..=MAX_TILES).contains(&self.tiles);
        if !valid || self.n_features_checked(x.len()).is_none_or(|f| f > MAX_FEATURES) {
            return;
        }
        let side = self.tiles + 1;
        let per_input = self.tilings * side;
        for (i, &xi) in x.iter().enumerate() {
            for j in 0..self.tilings {
                out.push(i * per_input + j * side + self.tile(xi, j, 1));
            }
        }
        if self.pairs {
            let base = x.len() * per_input;
            let per_pair = self.tilings * side * side;
            for (i, p) in x.windows(2).enumerate() {
                for j in 0..self.tilings {
                    let (a, b) = (self.tile(p[0], j, 1), self.tile(p[1], j, 3));
                    out.push(base + i * per_pair + j * side * side + a * side + b);
                }
            }
        }
    }
}

/// Linear Q(λ) over tile-coding features.
///
/// # Example
/// ```
/// use sonarq_learn::{AgentConfig, LinearConfig, LinearQ, Learner};
/// let mut lin = LinearQ::new(AgentConfig::default(), LinearConfig::default(), 7).unwrap();
/// let x = [0.2, -0.4, -1.0, -1.0, -1.0, -1.0, -0.4, 0.2];
/// let d = lin.step(&x, 0.0).unwrap();
/// assert!(d.action < 3);
/// lin.fail(&x, -1.0).unwrap();
/// ```
#[derive(Debug, Clone)]
pub struct LinearQ {
    config: AgentConfig,
    linear: LinearConfig,
    n_features: usize,
    /// M × F, action-major: `w[a·F + i]`.
    weights: Vec<f64>,
    /// Traces in the same layout.
    traces: Vec<f64>,
    /// Indices of the non-zero traces.
    active: Vec<usize>,
    /// The active features and action of the trial's previous step.
    previous: Option<(Vec<usize>, usize)>,
    rng: ChaCha8Rng,
    /// Scratch: the current input's features and action values (not learning state).
    features: Vec<usize>,
    q: Vec<f64>,
}

/// Equal when config, weights, traces, previous step and RNG are equal.
impl PartialEq for LinearQ {
    fn eq(&self, other: &Self) -> bool {
        self.config == other.config
            && self.linear == other.linear
            && self.weights == other.weights
            && self.traces == other.traces
            && self.previous == other.previous
            && self.rng == other.rng
    }
}

/// The previous step of a trial: its active features and action.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PreviousStep {
    features: Vec<usize>,
    action: usize,
}

/// The body of a linear checkpoint (after the header); matrices are lists of rows.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct LinearBody<M> {
    config: AgentConfig,
    linear: LinearConfig,
    /// M rows of F.
    weights: M,
    /// M rows of F.
    traces: M,
    previous: Option<PreviousStep>,
    rng: ChaCha8Rng,
}

impl LinearQ {
    /// A fresh learner: weights uniform in `[−0.1, 0.1] / |φ|` from
    /// `ChaCha8Rng::seed_from_u64(seed)` (so each `Q(x, a)` starts near 0), traces zero.
    /// `config.n_clusters` and `config.eta` are not used.
    pub fn new(config: AgentConfig, linear: LinearConfig, seed: u64) -> Result<Self> {
        config.validate()?;
        linear.validate(&config)?;
        let n_features = linear.n_features(config.n_inputs);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let scale = 1.0 / linear.n_active(config.n_inputs) as f64;
        let weights =
            (0..config.n_actions * n_features).map(|_| rng.random_range(-0.1..=0.1) * scale).collect();
        Ok(Self::from_parts(config, linear, weights, None, rng))
    }

    fn from_parts(
        config: AgentConfig,
        linear: LinearConfig,
        weights: Vec<f64>,
        previous: Option<(Vec<usize>, usize)>,
        rng: ChaCha8Rng,
    ) -> Self {
        let n_features = linear.n_features(config.n_inputs);
        let traces = vec![0.0; weights.len()];
        let q = vec![0.0; config.n_actions];
        Self {
            config,
            linear,
            n_features,
            weights,
            traces,
            active: Vec::new(),
            previous,
            rng,
            features: Vec::new(),
            q,
        }
    }

    /// The tile coder's parameters.
    pub fn linear(&self) -> &LinearConfig {
        &self.linear
    }

    /// Features per action F.
    pub fn n_features(&self) -> usize {
        self.n_features
    }

    /// Weights as M rows of F.
    pub fn weights(&self) -> Vec<Vec<f64>> {
        self.weights.chunks(self.n_features.max(1)).map(<[f64]>::to_vec).collect()
    }

    /// Traces as M rows of F.
    pub fn traces(&self) -> Vec<Vec<f64>> {
        self.traces.chunks(self.n_features.max(1)).map(<[f64]>::to_vec).collect()
    }

    /// Number of non-zero traces.
    pub fn active_traces(&self) -> usize {
        self.active.len()
    }

    /// `Q(x, a)` for every action, without learning.
    pub fn q_values(&mut self, x: &[f64]) -> Result<Vec<f64>> {
        check_input(x, self.config.n_inputs)?;
        self.load(x);
        Ok(self.q.clone())
    }

    /// Computes the features and action values of `x` into the scratch buffers.
    fn load(&mut self, x: &[f64]) {
        self.linear.features_into(x, &mut self.features);
        let f = self.n_features;
        for (a, q) in self.q.iter_mut().enumerate() {
            let w = &self.weights[a * f..(a + 1) * f];
            *q = self.features.iter().map(|&i| w[i]).sum();
        }
    }

    /// `Q(x′, a′)` of the previous step with the current weights.
    fn previous_q(&self) -> Option<f64> {
        let (features, a) = self.previous.as_ref()?;
        let w = &self.weights[a * self.n_features..(a + 1) * self.n_features];
        Some(features.iter().map(|&i| w[i]).sum())
    }

    /// `w += (α/|φ|)·δ·e` over the non-zero traces.
    fn apply_td(&mut self, delta: f64) {
        let step = self.config.alpha / self.linear.n_active(self.config.n_inputs) as f64 * delta;
        for &i in &self.active {
            self.weights[i] += step * self.traces[i];
        }
    }

    fn decay_traces(&mut self) {
        let (e, lam) = (&mut self.traces, self.config.lam);
        self.active.retain(|&i| {
            e[i] *= lam;
            if e[i] < TRACE_FLOOR {
                e[i] = 0.0;
                false
            } else {
                true
            }
        });
    }

    fn clear_trace_values(&mut self) {
        for &i in &self.active {
            self.traces[i] = 0.0;
        }
        self.active.clear();
    }

    /// Marks the current features for `action`.
    fn mark(&mut self, action: usize) {
        let base = action * self.n_features;
        for &i in &self.features {
            let j = base + i;
            if self.traces[j] == 0.0 {
                self.active.push(j);
            }
            self.traces[j] = match self.linear.traces {
                TraceKind::Replacing => 1.0,
                TraceKind::Accumulating => self.traces[j] + 1.0,
            };
        }
    }

    fn max_q(&self) -> f64 {
        self.q.iter().copied().fold(f64::NEG_INFINITY, f64::max)
    }

    /// Parses a checkpoint written by [`Learner::checkpoint_json`]; `path` only labels errors.
    pub fn from_checkpoint_json(text: &str, path: &Path) -> Result<Self> {
        checkpoint::from_json(text, path)
    }
}

impl Checkpointed for LinearQ {
    const KIND: LearnerKind = LearnerKind::Linear;
    type Body<'a> = LinearBody<RowsOf<'a>>;
    type Read = LinearBody<Rows>;

    fn body(&self) -> LinearBody<RowsOf<'_>> {
        let f = self.n_features;
        LinearBody {
            config: self.config.clone(),
            linear: self.linear,
            weights: RowsOf { data: &self.weights, n_cols: f },
            traces: RowsOf { data: &self.traces, n_cols: f },
            previous: self
                .previous
                .as_ref()
                .map(|(features, action)| PreviousStep { features: features.clone(), action: *action }),
            rng: self.rng.clone(),
        }
    }

    fn from_body(body: LinearBody<Rows>) -> Result<Self> {
        body.config.validate()?;
        body.linear.validate(&body.config)?;
        let (m, f) = (body.config.n_actions, body.linear.n_features(body.config.n_inputs));
        let weights = body.weights.checked("weights", (m, f))?;
        let traces = body.traces.checked("traces", (m, f))?;
        if let Some(&bad) = traces.iter().find(|&&e| e < 0.0) {
            return Err(LearnError::OutOfRange {
                what: "traces",
                value: bad.to_string(),
                reason: "must be >= 0",
            });
        }
        let n_active = body.linear.n_active(body.config.n_inputs);
        let previous = match body.previous {
            Some(p) if p.action < m && p.features.len() == n_active && p.features.iter().all(|&i| i < f) => {
                Some((p.features, p.action))
            }
            Some(p) => {
                return Err(LearnError::OutOfRange {
                    what: "previous",
                    value: format!("{} features, action {}", p.features.len(), p.action),
                    reason: "must hold the active features and an action of the tables",
                });
            }
            None => None,
        };
        let mut learner = Self::from_parts(body.config, body.linear, weights, previous, body.rng);
        learner.active = (0..traces.len()).filter(|&i| traces[i] != 0.0).collect();
        learner.traces = traces;
        Ok(learner)
    }
}

impl Learner for LinearQ {
    fn kind(&self) -> LearnerKind {
        LearnerKind::Linear
    }

    fn agent_config(&self) -> &AgentConfig {
        &self.config
    }

    fn size(&self) -> usize {
        self.n_features
    }

    fn step(&mut self, x: &[f64], reward: f64) -> Result<Decision> {
        check_input(x, self.config.n_inputs)?;
        check_reward(reward)?;
        self.load(x);
        let c = &self.config;
        let action = select_action(&self.q, argmax(&self.q), c, &mut self.rng);
        let max = self.max_q();
        let explored = self.q[action] < max;
        let td_error = self.previous_q().map(|q_prev| reward + c.gamma * max - q_prev);
        if let Some(delta) = td_error {
            self.apply_td(delta);
        }
        if self.config.watkins_cut && explored {
            self.clear_trace_values();
        } else {
            self.decay_traces();
        }
        self.mark(action);
        let features = match self.previous.take() {
            Some((mut buffer, _)) => {
                buffer.clone_from(&self.features);
                buffer
            }
            None => self.features.clone(),
        };
        self.previous = Some((features, action));
        Ok(Decision { action, cluster: Self::state_of(x), td_error })
    }

    fn fail(&mut self, x: &[f64], reward: f64) -> Result<FailureUpdate> {
        check_input(x, self.config.n_inputs)?;
        check_reward(reward)?;
        self.load(x);
        let bootstrap = if self.config.bootstrap_on_failure { self.config.gamma * self.max_q() } else { 0.0 };
        let td_error = self.previous_q().map(|q_prev| reward + bootstrap - q_prev);
        if let Some(delta) = td_error {
            self.apply_td(delta);
        }
        self.reset_traces();
        Ok(FailureUpdate { cluster: Self::state_of(x), td_error })
    }

    fn reset_traces(&mut self) {
        self.clear_trace_values();
        self.previous = None;
    }

    fn set_epsilon(&mut self, epsilon: f64) {
        self.config.set_epsilon(epsilon);
    }

    fn act(&mut self, x: &[f64]) -> Result<Decision> {
        check_input(x, self.config.n_inputs)?;
        self.load(x);
        Ok(Decision { action: argmax(&self.q), cluster: Self::state_of(x), td_error: None })
    }

    fn q_row(&self, _state: usize) -> &[f64] {
        &self.q
    }

    fn checkpoint_json_with(&self, context: Option<&serde_json::Value>) -> String {
        checkpoint::to_json(self, context)
    }
}

impl LinearQ {
    /// The recorded "state" of `x`: the mixed-radix cell of its inputs in 3 bins each (the
    /// [`GridQ`](crate::GridQ) cell with `bins = 3`; wrapping for L > 40). Only for logs: the
    /// learner itself generalises over features, not states.
    fn state_of(x: &[f64]) -> usize {
        uniform_cell(x, RECORDED_BINS)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_dimensional_tiles_by_hand() {
        // 2 tiles of width 1 over [−1, 1], 2 tilings: offsets 0 and 0.5.
        let c = LinearConfig { tilings: 2, tiles: 2, pairs: false, traces: TraceKind::Replacing };
        let mut f = Vec::new();
        c.features_into(&[-0.75], &mut f);
        // tiling 0: (0.25 + 0)/1 → 0; tiling 1: (0.25 + 0.5)/1 → 0, at index 3 + 0
        assert_eq!(f, vec![0, 3]);
        c.features_into(&[-0.25], &mut f);
        // tiling 0: 0.75 → 0; tiling 1: 1.25 → 1
        assert_eq!(f, vec![0, 4]);
        c.features_into(&[1.0], &mut f);
        // tiling 0: 2.0 → 2; tiling 1: 2.5 → 2
        assert_eq!(f, vec![2, 5]);
        assert_eq!((c.n_features(1), c.n_active(1)), (6, 2));
    }

    #[test]
    fn pair_tiles_use_the_asymmetric_offsets() {
        let c = LinearConfig { tilings: 4, tiles: 1, pairs: true, traces: TraceKind::Replacing };
        // width 2; offsets for tiling j: first dim (j mod 4)·0.5, second dim (3j mod 4)·0.5
        let mut f = Vec::new();
        c.features_into(&[0.2, 0.2], &mut f);
        // singles: 2 inputs × 4 tilings × 2 tiles = 16 features;
        // (1.2 + o)/2 = 0.6, 0.85, 1.1, 1.35 → tiles 0, 0, 1, 1 at 2j + t
        assert_eq!(&f[..8], &[0, 2, 5, 7, 8, 10, 13, 15]);
        // pair: tiling j has side² = 4 cells at 16 + 4j, index 2a + b; a = 0, 0, 1, 1 as above;
        // b offsets (3j mod 4)·0.5 = 0, 1.5, 1, 0.5 → (1.2 + o)/2 = 0.6, 1.35, 1.1, 0.85 → 0, 1, 1, 0
        assert_eq!(&f[8..], &[16, 20 + 1, 24 + 2 + 1, 28 + 2]);
        assert_eq!((c.n_features(2), c.n_active(2)), (16 + 16, 12));
    }

    #[test]
    fn an_update_moves_q_by_alpha_delta_like_a_table() {
        let config =
            AgentConfig { n_inputs: 1, n_actions: 2, alpha: 0.5, gamma: 0.5, lam: 0.5, ..Default::default() };
        let linear = LinearConfig { tilings: 2, tiles: 2, pairs: false, traces: TraceKind::Replacing };
        let mut l = LinearQ::new(config, linear, 0).unwrap();
        l.weights = vec![0.0; 12];
        l.weights[6] = 0.5; // action 1, feature 0
        l.weights[9] = 0.5; // action 1, feature 3 → Q([-0.75], 1) = 1
        let d = l.step(&[-0.75], 0.0).unwrap();
        assert_eq!((d.action, d.td_error), (1, None));
        assert_eq!(l.active_traces(), 2);
        // x = 1.0: features {2, 5}, Q = [0, 0]; δ = 1 + 0.5·0 − 1 = 0 → nothing moves
        let d = l.step(&[1.0], 1.0).unwrap();
        assert_eq!((d.action, d.td_error), (0, Some(0.0)));
        // failure: δ = −1 − Q([1.0], 0) = −1; w += (0.5/2)·(−1)·e; e = 1 for action 0, {2, 5},
        // 0.5 for action 1, {0, 3}
        let f = l.fail(&[1.0], -1.0).unwrap();
        assert_eq!(f.td_error, Some(-1.0));
        assert_eq!(l.q_values(&[1.0]).unwrap(), vec![-0.5, 0.0]);
        assert_eq!(l.q_values(&[-0.75]).unwrap(), vec![0.0, 1.0 - 0.25]);
        assert_eq!(l.active_traces(), 0);
    }

    #[test]
    fn accumulating_traces_add_up_and_replacing_ones_do_not() {
        let config = AgentConfig { n_inputs: 1, n_actions: 1, lam: 1.0, ..Default::default() };
        for (kind, want) in [(TraceKind::Replacing, 1.0), (TraceKind::Accumulating, 2.0)] {
            let linear = LinearConfig { tilings: 1, tiles: 1, pairs: false, traces: kind };
            let mut l = LinearQ::new(config.clone(), linear, 0).unwrap();
            l.step(&[0.0], 0.0).unwrap();
            l.step(&[0.0], 0.0).unwrap();
            assert_eq!(l.traces()[0].iter().copied().fold(0.0, f64::max), want, "{kind:?}");
        }
    }

    #[test]
    fn checkpoints_round_trip_mid_trial() {
        let mut l = LinearQ::new(AgentConfig::default(), LinearConfig::default(), 4).unwrap();
        for i in 0..5 {
            l.step(&[0.1 * f64::from(i); 8], 0.0).unwrap();
        }
        let text = l.checkpoint_json();
        let mut back = LinearQ::from_checkpoint_json(&text, Path::new("l.json")).unwrap();
        assert_eq!(back, l);
        let x = [0.5, 0.4, 0.1, -0.2, -0.9, 0.0, 0.3, 1.0];
        assert_eq!(back.step(&x, 0.0).unwrap(), l.step(&x, 0.0).unwrap());
        assert_eq!(back, l, "a loaded learner continues exactly");
        assert!(
            LinearQ::from_checkpoint_json(&text.replace("\"linear\",", "\"grid\","), Path::new("l")).is_err()
        );
    }
}
