//! Reward terms beyond the paper's −1 on failure: a reward per action and a cost of driving
//! close to walls. Off by default (the paper's reward); `--preset wander` turns them on.
//!
//! The reward of a policy step that did not fail is
//! `actions[a] − proximity_cost · (proximity_range_m − m) / (proximity_range_m − danger_zone_m)`
//! for `m < proximity_range_m`, where `a` is the action taken and `m` the smallest reading after
//! it; a failure gives −1 and nothing else. As in DESIGN.md, the learner sees it at its next
//! `step`.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// Largest magnitude of a per-action reward or of the proximity cost: a failure's −1 must stay
/// the dominant signal within a few steps.
pub const MAX_REWARD_TERM: f64 = 1.0;

/// The `[reward]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RewardConfig {
    /// Reward added when action `i` did not fail; empty (the default) adds nothing, else one
    /// value per action (e.g. `[0.02, 0, 0, -0.2]`: a little for driving straight, a cost for
    /// turning in place), each within ±[`MAX_REWARD_TERM`].
    pub actions: Vec<f64>,
    /// The cost at the danger zone of driving close to a wall, falling linearly to 0 at
    /// `proximity_range_m`; 0 (the default) is off. Within `[0, MAX_REWARD_TERM]`.
    pub proximity_cost: f64,
    /// Readings under this many metres cost `proximity_cost` pro rata. Default 0.4.
    pub proximity_range_m: f64,
}

impl Default for RewardConfig {
    fn default() -> Self {
        Self { actions: Vec::new(), proximity_cost: 0.0, proximity_range_m: 0.4 }
    }
}

impl RewardConfig {
    /// Whether any term is on (else every non-failing step is rewarded 0, as in the paper).
    pub fn is_shaped(&self) -> bool {
        !self.actions.is_empty() || self.proximity_cost != 0.0
    }

    /// Checks every term against `n_actions` and the danger zone (metres); the error names the
    /// dotted key, the value and the limit.
    pub fn validate(&self, n_actions: usize, danger_zone_m: f64) -> Result<()> {
        if !self.actions.is_empty() && self.actions.len() != n_actions {
            return Err(Error::invalid(
                "reward.actions",
                format!("{:?}", self.actions),
                format!("needs one value per action ({n_actions}) or none"),
            ));
        }
        if let Some((i, r)) =
            self.actions.iter().enumerate().find(|(_, r)| !(r.is_finite() && r.abs() <= MAX_REWARD_TERM))
        {
            return Err(Error::invalid(
                &format!("reward.actions[{i}]"),
                r,
                format!("must be finite and within ±{MAX_REWARD_TERM}"),
            ));
        }
        if !(0.0..=MAX_REWARD_TERM).contains(&self.proximity_cost) {
            return Err(Error::invalid(
                "reward.proximity_cost",
                self.proximity_cost,
                format!("must be within [0, {MAX_REWARD_TERM}]"),
            ));
        }
        if !(self.proximity_range_m.is_finite() && self.proximity_range_m > danger_zone_m) {
            return Err(Error::invalid(
                "reward.proximity_range_m",
                self.proximity_range_m,
                format!("must be finite and above env.danger_zone_m = {danger_zone_m}"),
            ));
        }
        Ok(())
    }

    /// The reward of a non-failing policy step that took `action` and then read `readings_m`.
    pub fn of_step(&self, action: usize, readings_m: &[f64], danger_zone_m: f64) -> f64 {
        let mut reward = self.actions.get(action).copied().unwrap_or(0.0);
        if self.proximity_cost > 0.0 {
            let nearest = readings_m.iter().copied().fold(f64::INFINITY, f64::min);
            if nearest < self.proximity_range_m {
                let depth = (self.proximity_range_m - nearest) / (self.proximity_range_m - danger_zone_m);
                reward -= self.proximity_cost * depth.min(1.0);
            }
        }
        reward
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wander() -> RewardConfig {
        RewardConfig { actions: vec![0.02, 0.0, 0.0, -0.2], proximity_cost: 0.1, proximity_range_m: 0.4 }
    }

    #[test]
    fn the_default_is_the_papers_zero() {
        let r = RewardConfig::default();
        assert!(!r.is_shaped());
        assert_eq!(r.of_step(0, &[0.16, 3.0], 0.15), 0.0);
        r.validate(3, 0.15).unwrap();
    }

    #[test]
    fn terms_add_up_and_the_proximity_cost_is_pro_rata() {
        let r = wander();
        assert_eq!(r.of_step(0, &[1.0, 2.0], 0.15), 0.02);
        assert_eq!(r.of_step(3, &[1.0], 0.15), -0.2);
        // Halfway between the danger zone (0.15) and the range (0.4): half the cost.
        assert!((r.of_step(1, &[3.0, 0.275], 0.15) + 0.05).abs() < 1e-12);
        assert!((r.of_step(0, &[0.15], 0.15) - (0.02 - 0.1)).abs() < 1e-12);
        assert!((r.of_step(0, &[0.0], 0.15) - (0.02 - 0.1)).abs() < 1e-12, "capped at the full cost");
    }

    #[test]
    fn bad_terms_are_named_with_their_limits() {
        let cases: [(RewardConfig, &str); 4] = [
            (RewardConfig { actions: vec![0.1, 0.2], ..wander() }, "reward.actions"),
            (RewardConfig { actions: vec![0.0, 0.0, f64::NAN, 0.0], ..wander() }, "reward.actions[2]"),
            (RewardConfig { proximity_cost: 2.0, ..wander() }, "reward.proximity_cost"),
            (RewardConfig { proximity_range_m: 0.1, ..wander() }, "reward.proximity_range_m"),
        ];
        for (config, key) in cases {
            let msg = config.validate(4, 0.15).unwrap_err().to_string();
            assert!(msg.contains(key), "{key}: {msg}");
        }
    }
}
