//! The `task` key and the `[goal]` table of the run configuration.

use serde::{Deserialize, Serialize};
use sonarq_learn::PolarCoder;
use sonarq_sim::goal::GoalConfig;

use crate::error::{Error, Result};

/// What a run asks of the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TaskKind {
    /// The paper's: wander without failing (the only reward is −1 on a failure).
    #[default]
    Wander,
    /// Reach goal after goal ([`sonarq_sim::goal`]) without failing.
    Goal,
}

impl TaskKind {
    /// The name written in configs and summaries.
    pub fn name(self) -> &'static str {
        match self {
            Self::Wander => "wander",
            Self::Goal => "goal",
        }
    }
}

/// How goal seeking is coordinated with obstacle avoidance.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Coordination {
    /// One learner over the coded ranges and a coarse code of the goal's bearing and distance
    /// ([`PolarCoder`]), rewarded +`reach_reward` on a reach, −1 on a failure, plus progress
    /// shaping.
    #[default]
    Coded,
    /// Two behaviours: the learner avoids (over the ranges alone, rewarded −1 on a failure) while
    /// any front reading is under `avoid_below_m`; otherwise a rule turns toward the goal (the
    /// action whose turn is nearest the bearing).
    Arbitrated,
}

/// Largest accepted `avoid_below_m` and `front_deg` bounds.
const MAX_AVOID_BELOW_M: f64 = 10.0;

/// The `[goal]` table: the task (`[goal.task]`), the goal's code (`[goal.coding]`), the
/// coordination and the reward.
///
/// ```toml
/// [goal]
/// coordination = "coded"     # or "arbitrated"
/// reach_reward = 1.0
/// progress_weight = 1.0      # potential-based shaping, Φ = −weight · path distance
/// avoid_below_m = 0.6        # arbitrated: the learner avoids while a front reading is under it
/// front_deg = 90.0           # sonars within ±front_deg of ahead are the front ones
/// [goal.task]                # sonarq_sim::goal::GoalConfig
/// goal_radius_m = 0.3
/// [goal.coding]              # sonarq_learn::PolarCoder
/// bearing_units = 4
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GoalRunConfig {
    /// How goal seeking and avoidance are combined. Default [`Coordination::Coded`].
    pub coordination: Coordination,
    /// Reward of a reached goal (coded coordination), within `[0, 10]`. Default 1.
    pub reach_reward: f64,
    /// Weight of the progress shaping `γΦ(s′) − Φ(s)`, `Φ = −weight · path distance (m)`
    /// (Ng, Harada & Russell 1999: potential-based shaping keeps the optimal policy); 0 is off.
    /// Within `[0, 10]`. Default 1.
    pub progress_weight: f64,
    /// Arbitrated: the learned avoider acts while any front reading is under this many metres.
    /// Default 0.6.
    pub avoid_below_m: f64,
    /// Sonars whose heading is within ±this many degrees are front sonars. Default 90.
    pub front_deg: f64,
    /// The task: goals, radius, budget, noise.
    pub task: GoalConfig,
    /// The goal's coarse code (coded coordination).
    pub coding: PolarCoder,
}

impl Default for GoalRunConfig {
    fn default() -> Self {
        Self {
            coordination: Coordination::Coded,
            reach_reward: 1.0,
            progress_weight: 1.0,
            avoid_below_m: 0.6,
            front_deg: 90.0,
            task: GoalConfig::default(),
            coding: PolarCoder::default(),
        }
    }
}

impl GoalRunConfig {
    /// Inputs the goal adds to the learner's: the code's length when coded, else none.
    pub fn extra_inputs(&self) -> usize {
        match self.coordination {
            Coordination::Coded => self.coding.len(),
            Coordination::Arbitrated => 0,
        }
    }

    /// Checks this table's own keys (the run config checks `[goal.task]` and `[goal.coding]`);
    /// the error names the key under `goal.` with its value and limit.
    pub fn validate(&self) -> Result<()> {
        let within = |key: &str, v: f64, hi: f64| {
            if v.is_finite() && (0.0..=hi).contains(&v) {
                Ok(())
            } else {
                Err(Error::invalid(key, v, format!("must be within [0, {hi}]")))
            }
        };
        within("goal.reach_reward", self.reach_reward, 10.0)?;
        within("goal.progress_weight", self.progress_weight, 10.0)?;
        within("goal.avoid_below_m", self.avoid_below_m, MAX_AVOID_BELOW_M)?;
        within("goal.front_deg", self.front_deg, 180.0)?;
        Ok(())
    }
}
