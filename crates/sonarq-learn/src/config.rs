//! Agent parameters, with the paper's defaults and validation.

use serde::{Deserialize, Serialize};

use crate::error::{LearnError, Result};
use crate::limits::{
    MAX_ACTIONS, MAX_CLUSTERS, MAX_INPUTS, PAIR_BYTES, WEIGHT_BYTES, at_most, bytes_text, kohonen_bytes,
    product, within_budget,
};

/// The paper's input length L, one per front sonar; the hot loops have unrolled code for it.
pub const PAPER_INPUTS: usize = 8;

/// How the agent picks an action from its winner's Q row while learning.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum PolicyKind {
    /// The paper's policy: argmax Q, ties to the lowest index. Draws no random numbers.
    #[default]
    Greedy,
    /// With probability `epsilon` a uniformly random action, else greedy.
    EpsilonGreedy,
    /// Boltzmann sampling, `p_i ∝ exp(Q_i / temperature)`.
    Softmax,
}

impl PolicyKind {
    /// Parses a policy name (`greedy`, `epsilon_greedy`, `softmax`; `-` and `_` both accepted).
    pub fn from_name(name: &str) -> Result<Self> {
        match name.replace('-', "_").as_str() {
            "greedy" => Ok(Self::Greedy),
            "epsilon_greedy" | "egreedy" => Ok(Self::EpsilonGreedy),
            "softmax" | "boltzmann" => Ok(Self::Softmax),
            _ => Err(LearnError::InvalidConfig {
                field: "policy",
                value: format!("{name:?}"),
                reason: "expected one of greedy, epsilon_greedy, softmax",
            }),
        }
    }

    /// The canonical name, as written in configs.
    pub fn name(self) -> &'static str {
        match self {
            Self::Greedy => "greedy",
            Self::EpsilonGreedy => "epsilon_greedy",
            Self::Softmax => "softmax",
        }
    }
}

/// Every parameter of an [`Agent`](crate::Agent). Defaults are the paper's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AgentConfig {
    /// Number of Kohonen clusters (discrete states) N.
    pub n_clusters: usize,
    /// Number of inputs L (sonars).
    pub n_inputs: usize,
    /// Number of actions M.
    pub n_actions: usize,
    /// Kohonen learning rate η, in (0, 1].
    pub eta: f64,
    /// Q learning rate α, in (0, 1].
    pub alpha: f64,
    /// Discount factor γ, in [0, 1).
    pub gamma: f64,
    /// Trace decay λ, in [0, 1].
    pub lam: f64,
    /// Bootstrap on failure (eq. 9 read literally) instead of a terminal update.
    pub bootstrap_on_failure: bool,
    /// Action-selection policy while learning.
    pub policy: PolicyKind,
    /// Exploration probability of `epsilon_greedy`, in [0, 1].
    pub epsilon: f64,
    /// With `epsilon_greedy`, a training run lowers ε linearly from `epsilon` to 0 over this
    /// many policy steps, then acts greedily ([`AgentConfig::epsilon_at`]); 0 (the default) keeps
    /// ε constant. Not written when 0, so checkpoints and configs of runs without a schedule
    /// stay byte for byte what earlier versions wrote and read.
    #[serde(skip_serializing_if = "is_zero")]
    pub epsilon_decay_steps: u64,
    /// Temperature of `softmax`, > 0.
    pub temperature: f64,
    /// Watkins's Q(λ): cut all traces when a non-greedy action is taken.
    pub watkins_cut: bool,
}

impl Default for AgentConfig {
    fn default() -> Self {
        Self {
            n_clusters: 30,
            n_inputs: PAPER_INPUTS,
            n_actions: 3,
            eta: 0.01,
            alpha: 0.05,
            gamma: 0.99,
            lam: 0.05,
            bootstrap_on_failure: false,
            policy: PolicyKind::Greedy,
            epsilon: 0.1,
            epsilon_decay_steps: 0,
            temperature: 1.0,
            watkins_cut: false,
        }
    }
}

/// Whether `n` is 0 (serde's `skip_serializing_if` takes a reference).
#[expect(clippy::trivially_copy_pass_by_ref, reason = "serde passes fields by reference")]
fn is_zero(n: &u64) -> bool {
    *n == 0
}

fn check(ok: bool, field: &'static str, value: impl std::fmt::Display, reason: &'static str) -> Result<()> {
    if ok { Ok(()) } else { Err(LearnError::InvalidConfig { field, value: value.to_string(), reason }) }
}

impl AgentConfig {
    /// ε at policy step `step` of a run: `epsilon · max(0, 1 − step / epsilon_decay_steps)`, or
    /// `epsilon` when `epsilon_decay_steps` is 0.
    pub fn epsilon_at(&self, step: u64) -> f64 {
        if self.epsilon_decay_steps == 0 {
            return self.epsilon;
        }
        let left = 1.0 - step as f64 / self.epsilon_decay_steps as f64;
        self.epsilon * left.max(0.0)
    }

    /// Sets ε (what a schedule does each step), clamped to [0, 1]; NaN sets 0.
    pub fn set_epsilon(&mut self, epsilon: f64) {
        self.epsilon = if epsilon.is_nan() { 0.0 } else { epsilon.clamp(0.0, 1.0) };
    }

    /// Checks every field against DESIGN.md's ranges and the sizes against their
    /// [`limits`](crate::limits) ([`MAX_CLUSTERS`], [`MAX_INPUTS`], [`MAX_ACTIONS`], and the
    /// Kohonen agent's tables within [`MAX_TABLE_BYTES`](crate::limits::MAX_TABLE_BYTES)); the
    /// error names the first bad field. Nothing is allocated.
    pub fn validate(&self) -> Result<()> {
        let (n, l, m) = (self.n_clusters, self.n_inputs, self.n_actions);
        check(n >= 1, "agent.n_clusters", n, "must be >= 1")?;
        check(l >= 1, "agent.n_inputs", l, "must be >= 1")?;
        check(m >= 1, "agent.n_actions", m, "must be >= 1")?;
        let pairs = || format!("Q and traces would need {}", bytes_text(product(n, m, PAIR_BYTES)));
        at_most("agent.n_clusters", n, MAX_CLUSTERS, pairs)?;
        at_most("agent.n_inputs", l, MAX_INPUTS, || {
            format!("the weights would need {}", bytes_text(product(n, l, WEIGHT_BYTES)))
        })?;
        at_most("agent.n_actions", m, MAX_ACTIONS, pairs)?;
        within_budget("the kohonen learner's tables", kohonen_bytes(n, l, m), || {
            format!(
                "`agent.n_clusters` = {n} × (`agent.n_inputs` = {l} weights + `agent.n_actions` = {m} actions)"
            )
        })?;
        check(self.eta > 0.0 && self.eta <= 1.0, "agent.eta", self.eta, "must be in (0, 1]")?;
        check(self.alpha > 0.0 && self.alpha <= 1.0, "agent.alpha", self.alpha, "must be in (0, 1]")?;
        check((0.0..1.0).contains(&self.gamma), "agent.gamma", self.gamma, "must be in [0, 1)")?;
        check((0.0..=1.0).contains(&self.lam), "agent.lam", self.lam, "must be in [0, 1]")?;
        check((0.0..=1.0).contains(&self.epsilon), "agent.epsilon", self.epsilon, "must be in [0, 1]")?;
        check(
            self.temperature > 0.0 && self.temperature.is_finite(),
            "agent.temperature",
            self.temperature,
            "must be finite and > 0",
        )?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_papers() {
        let c = AgentConfig::default();
        assert_eq!((c.n_clusters, c.n_inputs, c.n_actions), (30, 8, 3));
        assert_eq!((c.eta, c.alpha, c.gamma, c.lam), (0.01, 0.05, 0.99, 0.05));
        assert_eq!(c.policy, PolicyKind::Greedy);
        assert!(!c.bootstrap_on_failure);
        c.validate().expect("defaults are valid");
    }

    #[test]
    fn epsilon_decays_linearly_to_zero_and_stays() {
        let mut c = AgentConfig { epsilon: 0.1, epsilon_decay_steps: 80_000, ..AgentConfig::default() };
        assert_eq!(c.epsilon_at(0), 0.1);
        assert!((c.epsilon_at(40_000) - 0.05).abs() < 1e-15);
        assert_eq!((c.epsilon_at(80_000), c.epsilon_at(u64::MAX)), (0.0, 0.0));
        c.epsilon_decay_steps = 0;
        assert_eq!(c.epsilon_at(1_000_000), 0.1);
        c.set_epsilon(f64::NAN);
        assert_eq!(c.epsilon, 0.0);
        c.set_epsilon(7.0);
        assert_eq!(c.epsilon, 1.0);
    }

    #[test]
    fn each_bad_field_is_named_with_its_value() {
        type Case = (fn(&mut AgentConfig), &'static str, &'static str);
        let cases: [Case; 11] = [
            (|c| c.n_clusters = 0, "n_clusters", "0"),
            (|c| c.n_inputs = 0, "n_inputs", "0"),
            (|c| c.n_actions = 0, "n_actions", "0"),
            (|c| c.eta = 0.0, "eta", "0"),
            (|c| c.eta = 1.5, "eta", "1.5"),
            (|c| c.alpha = f64::NAN, "alpha", "NaN"),
            (|c| c.gamma = 1.0, "gamma", "1"),
            (|c| c.lam = -0.1, "lam", "-0.1"),
            (|c| c.epsilon = 2.0, "epsilon", "2"),
            (|c| c.temperature = 0.0, "temperature", "0"),
            (|c| c.temperature = f64::INFINITY, "temperature", "inf"),
        ];
        for (mutate, field, value) in cases {
            let mut c = AgentConfig::default();
            mutate(&mut c);
            let msg = c.validate().expect_err(field).to_string();
            assert!(msg.contains(field) && msg.contains(value), "{field}: {msg}");
        }
    }

    #[test]
    fn boundary_values_are_accepted() {
        let c = AgentConfig { eta: 1.0, alpha: 1.0, gamma: 0.0, lam: 0.0, ..AgentConfig::default() };
        c.validate().expect("lower/upper bounds are inclusive where DESIGN.md says so");
        let c = AgentConfig { lam: 1.0, epsilon: 0.0, ..AgentConfig::default() };
        c.validate().expect("lam = 1 and epsilon = 0 are valid");
    }

    #[test]
    fn unknown_keys_are_rejected_and_missing_keys_default() {
        let err = serde_json::from_str::<AgentConfig>(r#"{"n_clusters": 20, "etaa": 0.1}"#)
            .expect_err("unknown key");
        assert!(err.to_string().contains("etaa"), "{err}");
        let c: AgentConfig = serde_json::from_str(r#"{"n_clusters": 20, "policy": "softmax"}"#).unwrap();
        assert_eq!(c.n_clusters, 20);
        assert_eq!(c.policy, PolicyKind::Softmax);
        assert_eq!(c.alpha, 0.05);
    }

    #[test]
    fn policy_names_round_trip() {
        for p in [PolicyKind::Greedy, PolicyKind::EpsilonGreedy, PolicyKind::Softmax] {
            assert_eq!(PolicyKind::from_name(p.name()).unwrap(), p);
        }
        assert_eq!(PolicyKind::from_name("epsilon-greedy").unwrap(), PolicyKind::EpsilonGreedy);
        let msg = PolicyKind::from_name("random").unwrap_err().to_string();
        assert!(msg.contains("random"), "{msg}");
    }
}
