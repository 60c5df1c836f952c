//! The run configuration: every agent, robot, sonar and run parameter, in one TOML file.
//!
//! Every key is optional; unknown keys are errors. The effective configuration of a run is
//! written by `train --print-config`:
//!
//! ```toml
//! seed = 0                 # fixes the whole run, bit for bit
//! steps = 100000           # policy steps
//! window = 1000            # steps per metrics.csv row
//! trajectory_steps = 3000  # the last steps drawn in trajectory.png
//! learner = "kohonen"      # or "grid" ([grid] bins), "linear" ([linear] tilings, tiles, ...)
//!                          # or "grow" ([grow] max_clusters, threshold)
//!
//! [agent]                  # sonarq_learn::AgentConfig: n_clusters, eta, alpha, gamma, lam,
//! n_clusters = 30          # policy, epsilon, temperature, watkins_cut, bootstrap_on_failure
//!
//! [grid]                   # learner = "grid": tabular Q(λ) over bins^L cells
//! bins = 3
//!
//! [linear]                 # learner = "linear": tile coding (tilings, tiles, pairs, traces)
//! tilings = 8
//!
//! [coding]                 # eq. 12's active range, metres
//! range_min_m = 0.15
//! range_max_m = 2.5
//!
//! [env]                    # sonarq_sim::EnvConfig: danger_zone_m, safe_margin_m, ...
//! [env.robot]
//! preset = "p2dx"
//! [env.sonar]
//! rays = 5
//!
//! [record]                 # run.mcap: every = 0 (off), 1 (every step) or k
//! every = 10
//! ```

use std::path::Path;

use serde::{Deserialize, Serialize};
use sonarq_learn::{AgentConfig, CoarseCoder, GridConfig, GrowConfig, LearnerKind, LinearConfig};
use sonarq_record::RecordConfig;
use sonarq_sim::EnvConfig;

use crate::error::{Error, Result};

/// Everything a training or evaluation run needs besides the world.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RunConfig {
    /// The seed of the agent's and the simulator's random streams.
    pub seed: u64,
    /// Policy steps to run.
    pub steps: u64,
    /// Policy steps per learning-curve window (one `metrics.csv` row each).
    pub window: u64,
    /// How many of the final policy steps `trajectory.png` shows (0: the whole run).
    pub trajectory_steps: u64,
    /// Which learner: the paper's Kohonen agent (default) or a baseline.
    pub learner: LearnerKind,
    /// The learning agent: the Kohonen layer's N and η, and what every learner shares (α, γ, λ,
    /// policy, inputs, actions).
    pub agent: AgentConfig,
    /// The grid of `learner = "grid"`.
    pub grid: GridConfig,
    /// The tile coder of `learner = "linear"`.
    pub linear: LinearConfig,
    /// The growth rule of `learner = "grow"`.
    pub grow: GrowConfig,
    /// Coarse coding of the sonar ranges.
    pub coding: CoarseCoder,
    /// World, robot, sonar, failure and recovery parameters.
    pub env: EnvConfig,
    /// The MCAP log.
    pub record: RecordConfig,
}

/// Default number of policy steps: about 10 km of driving, enough for the paper's agent to learn.
pub const DEFAULT_STEPS: u64 = 100_000;

/// Default MCAP density: every 10th step (about 55 bytes per policy step).
pub const DEFAULT_RECORD_EVERY: u64 = 10;

impl Default for RunConfig {
    fn default() -> Self {
        Self {
            seed: 0,
            steps: DEFAULT_STEPS,
            window: 1000,
            trajectory_steps: 3000,
            learner: LearnerKind::Kohonen,
            agent: AgentConfig::default(),
            grid: GridConfig::default(),
            linear: LinearConfig::default(),
            grow: GrowConfig::default(),
            coding: CoarseCoder::default(),
            env: EnvConfig::default(),
            record: RecordConfig { every: DEFAULT_RECORD_EVERY, ..RecordConfig::default() },
        }
    }
}

impl RunConfig {
    /// Parses TOML text; `source` names the file in errors (with line and column).
    pub fn from_toml_str(text: &str, source: &str) -> Result<Self> {
        let config: Self = toml::from_str(text).map_err(|e| {
            let (line, column) = e.span().map_or((0, 0), |span| line_column(text, span.start));
            Error::Config { file: source.to_owned(), line, column, message: e.message().to_owned() }
        })?;
        Ok(config)
    }

    /// Reads a TOML config file.
    pub fn from_file(path: &Path) -> Result<Self> {
        let text =
            std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.to_owned(), source })?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// The configuration as TOML (what `--print-config` writes).
    pub fn to_toml_string(&self) -> Result<String> {
        toml::to_string(self).map_err(|e| Error::Invalid { field: "config", message: e.to_string() })
    }

    /// Checks every part; the error names the field and its value.
    pub fn validate(&self) -> Result<()> {
        if self.steps == 0 {
            return Err(Error::Invalid { field: "steps", message: "must be at least 1".into() });
        }
        if self.window == 0 {
            return Err(Error::Invalid { field: "window", message: "must be at least 1".into() });
        }
        self.agent.validate()?;
        match self.learner {
            LearnerKind::Kohonen => {}
            LearnerKind::Grid => self.grid.validate(&self.agent)?,
            LearnerKind::Linear => self.linear.validate(&self.agent)?,
            LearnerKind::Grow => self.grow.validate(&self.agent)?,
        }
        CoarseCoder::new(self.coding.range_min_m, self.coding.range_max_m)?;
        self.env.validate()?;
        self.record.validate()?;
        let (sonars, actions) = (self.env.robot.sonars.len(), self.env.actions.len());
        if self.agent.n_inputs != sonars {
            return Err(Error::Invalid {
                field: "agent.n_inputs",
                message: format!("is {} but the robot has {sonars} sonars", self.agent.n_inputs),
            });
        }
        if self.agent.n_actions != actions {
            return Err(Error::Invalid {
                field: "agent.n_actions",
                message: format!("is {} but the action set has {actions} actions", self.agent.n_actions),
            });
        }
        Ok(())
    }
}

/// 1-based line and column of byte offset `at` in `text`.
fn line_column(text: &str, at: usize) -> (usize, usize) {
    let before = &text[..at.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_round_trip_through_toml() {
        let config = RunConfig::default();
        let text = config.to_toml_string().unwrap();
        assert_eq!(RunConfig::from_toml_str(&text, "x.toml").unwrap(), config);
        config.validate().unwrap();
    }

    #[test]
    fn partial_files_keep_defaults() {
        let c = RunConfig::from_toml_str("steps = 5\n[agent]\nn_clusters = 20\n", "c.toml").unwrap();
        assert_eq!((c.steps, c.agent.n_clusters, c.agent.alpha), (5, 20, 0.05));
    }

    #[test]
    fn unknown_keys_name_file_line_and_key() {
        let err = RunConfig::from_toml_str("steps = 5\n[agent]\nclusters = 20\n", "c.toml").unwrap_err();
        let msg = err.to_string();
        assert!(msg.starts_with("c.toml:3:"), "{msg}");
        assert!(msg.contains("clusters"), "{msg}");
    }

    #[test]
    fn learner_tables_parse_and_reject_unknown_keys() {
        let c = RunConfig::from_toml_str("learner = \"grid\"\n[grid]\nbins = 4\n", "c.toml").unwrap();
        assert_eq!((c.learner, c.grid.bins), (LearnerKind::Grid, 4));
        let c = RunConfig::from_toml_str("learner = \"linear\"\n[linear]\ntilings = 2\n", "c.toml").unwrap();
        assert_eq!((c.learner, c.linear.tilings, c.linear.tiles), (LearnerKind::Linear, 2, 4));
        let err = RunConfig::from_toml_str("[grid]\nbinz = 4\n", "c.toml").unwrap_err().to_string();
        assert!(err.starts_with("c.toml:2:") && err.contains("binz"), "{err}");
        let err = RunConfig::from_toml_str("learner = \"dqn\"\n", "c.toml").unwrap_err().to_string();
        assert!(err.contains("dqn"), "{err}");
        let c =
            RunConfig { learner: LearnerKind::Grid, grid: GridConfig { bins: 0 }, ..RunConfig::default() };
        assert!(c.validate().unwrap_err().to_string().contains("grid.bins"));
        let text =
            RunConfig { learner: LearnerKind::Linear, ..RunConfig::default() }.to_toml_string().unwrap();
        assert_eq!(RunConfig::from_toml_str(&text, "x").unwrap().learner, LearnerKind::Linear);
    }

    #[test]
    fn invalid_values_name_the_field() {
        let mut c = RunConfig { steps: 0, ..RunConfig::default() };
        assert!(c.validate().unwrap_err().to_string().contains("steps"));
        c.steps = 10;
        c.agent.n_inputs = 5;
        assert!(c.validate().unwrap_err().to_string().contains("agent.n_inputs"));
        c.agent.n_inputs = 8;
        c.agent.gamma = 1.5;
        assert!(c.validate().unwrap_err().to_string().contains("gamma"));
    }
}
