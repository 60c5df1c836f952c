//! The run configuration: one schema for every key, its default, unit and validation.
//!
//! [`RunConfig`] is the single definition. TOML files, CLI flags and Python keywords all become
//! layers of one [`ConfigLayers`] (later layers win key by key) that is deserialised into it once,
//! under the same dotted names everywhere (`agent.n_clusters`, `env.sonar.rays`); the result is
//! validated once into a [`ValidConfig`], the only form a run accepts. Every key is optional;
//! unknown keys are errors. The effective configuration of a run is written by
//! `train --print-config`:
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
//! [coding]                 # eq. 12's active range, metres; scale = "linear" or "log";
//! range_min_m = 0.15       # min_of_last = k: each input is its sonar's minimum of k readings
//! range_max_m = 2.5
//!
//! [reward]                 # terms beyond the paper's −1 (all off by default): actions = [..]
//! proximity_cost = 0.0     # per action, proximity_cost below proximity_range_m
//!
//! [env]                    # sonarq_sim::EnvConfig: danger_zone_m, safe_margin_m, ...
//! [env.robot]
//! preset = "p2dx"
//! [env.sonar]
//! rays = 5
//!
//! [record]                 # run.mcap: every = 0 (off), 1 (every step) or k
//! every = 10
//!
//! [worlds]                 # several worlds: switch_every; restarts: restart_every
//! switch_every = 10000
//!
//! [robots]                 # several robots in one world (train --robots K)
//! count = 1
//!
//! [map]                    # sonarq_map::MapConfig: occupancy-grid mapping (train --map)
//! enabled = false          # resolution_m, l_free, l_occ, ..., [map.odometry] noise
//!
//! [live]                   # the live view, Foxglove WebSocket protocol (train --live)
//! enabled = false
//! address = "127.0.0.1"
//! port = 8765              # 0: a free port, printed at start
//! rate = "realtime"        # or steps per second (a number), or "max"
//! ```
//!
//! A preset ([`presets`], `--preset wander`) is a layer under the file and the flags.

pub mod goal;
mod layers;
pub mod presets;
mod robots;
mod trained_keys;

use std::ops::Deref;
use std::path::Path;

use serde::{Deserialize, Serialize};
use sonarq_learn::{AgentConfig, CoarseCoder, GridConfig, GrowConfig, LearnError, LearnerKind, LinearConfig};
use sonarq_map::{MapConfig, MapError};
use sonarq_record::live::{LiveAddress, LiveConfig, LiveRate};
use sonarq_record::{RecordConfig, RecordError};
use sonarq_sim::{EnvConfig, SimError};

use crate::error::{Error, Result};
use crate::reward::RewardConfig;

pub use crate::error::KeyProblem;
pub use goal::{Coordination, GoalRunConfig, TaskKind};
pub use layers::{ConfigLayers, MAX_CONFIG_BYTES};
pub use robots::RobotsConfig;
pub use trained_keys::{TRAINED_KEYS, value_at};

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
    /// Coarse coding of the sonar ranges (and the min-of-last-k filter before it).
    pub coding: CoarseCoder,
    /// Reward terms beyond the paper's −1 on failure (off by default).
    pub reward: RewardConfig,
    /// World, robot, sonar, failure and recovery parameters.
    pub env: EnvConfig,
    /// The MCAP log.
    pub record: RecordConfig,
    /// How a run moves between worlds, and its restarts.
    pub worlds: WorldsConfig,
    /// Map building while the robot drives (`enabled`, the grid, the sensor model, odometry
    /// noise): `map.yaml`, `map.pgm`, `map.png` and `summary.json`'s `map`.
    pub map: MapConfig,
    /// The live view over the Foxglove WebSocket protocol (`train --live`), independent of the
    /// log: the first world's topics, paced to `live.rate`.
    pub live: LiveConfig,
    /// The task: `wander` (the paper's, default) or `goal` (goal seeking, `[goal]`).
    pub task: TaskKind,
    /// Goal seeking: the task, the goal's code, the coordination and the reward (used when
    /// `task = "goal"`).
    pub goal: GoalRunConfig,
    /// Several robots in one world (`count`, default 1).
    pub robots: RobotsConfig,
}

/// How a run over several worlds (`--world A --world B`, `gen:maze:0..9`) moves between them,
/// and how often training restarts from a random pose.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WorldsConfig {
    /// Move on to the next world (at its start pose) every this many policy steps; 0 = only
    /// after an external reset (which also moves on). Default 10 000.
    pub switch_every: u64,
    /// Training only: every this many policy steps end the trial (traces cleared, no terminal
    /// update) and place the robot at a seeded random free pose of its world, so that one
    /// corner cannot fill the whole run; 0 (the default) never.
    pub restart_every: u64,
}

impl Default for WorldsConfig {
    fn default() -> Self {
        Self { switch_every: 10_000, restart_every: 0 }
    }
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
            reward: RewardConfig::default(),
            env: EnvConfig::default(),
            record: RecordConfig { every: DEFAULT_RECORD_EVERY, ..RecordConfig::default() },
            worlds: WorldsConfig::default(),
            map: MapConfig::default(),
            live: LiveConfig::default(),
            task: TaskKind::Wander,
            goal: GoalRunConfig::default(),
            robots: RobotsConfig::default(),
        }
    }
}

impl RunConfig {
    /// Parses TOML text; `source` names the file in errors (with line and column).
    pub fn from_toml_str(text: &str, source: &str) -> Result<Self> {
        let mut layers = ConfigLayers::new();
        layers.add_toml(text, source)?;
        layers.build()
    }

    /// Reads a TOML config file (at most [`MAX_CONFIG_BYTES`]).
    pub fn from_file(path: &Path) -> Result<Self> {
        let mut layers = ConfigLayers::new();
        layers.add_file(path)?;
        layers.build()
    }

    /// The configuration as TOML (what `--print-config` writes).
    pub fn to_toml_string(&self) -> Result<String> {
        toml::to_string(self).map_err(|e| Error::invalid("config", "", e.to_string()))
    }

    /// Checks every part, once; the error names the field by its dotted key (`agent.gamma`), its
    /// value and what it must be.
    pub fn validate(self) -> Result<ValidConfig> {
        if self.steps == 0 {
            return Err(Error::invalid("steps", 0, "must be at least 1"));
        }
        if self.window == 0 {
            return Err(Error::invalid("window", 0, "must be at least 1"));
        }
        self.validate_learner()?;
        self.coding.validate().map_err(|e| learn_field("coding", e))?;
        self.env.validate().map_err(|e| sim_field("env", e))?;
        self.reward.validate(self.env.actions.len(), self.env.danger_zone_m)?;
        self.record.validate().map_err(|e| record_field("record", e))?;
        self.map.validate().map_err(map_field)?;
        self.live.validate().map_err(|e| record_field("live", e))?;
        self.goal.validate()?;
        self.goal.task.validate().map_err(|e| sim_field("goal.task", e))?;
        self.goal.coding.validate().map_err(|e| learn_field("goal.coding", e))?;
        self.robots.validate(&self)?;
        let (sonars, actions) = (self.env.robot.sonars.len(), self.env.actions.len());
        let inputs = self.n_inputs();
        if self.agent.n_inputs != inputs {
            let goal = if inputs == sonars {
                String::new()
            } else {
                format!(" plus the goal's {}", inputs - sonars)
            };
            return Err(Error::invalid(
                "agent.n_inputs",
                self.agent.n_inputs,
                format!("must equal the robot's {sonars} sonars{goal} ({inputs})"),
            ));
        }
        if self.agent.n_actions != actions {
            return Err(Error::invalid(
                "agent.n_actions",
                self.agent.n_actions,
                format!("must equal the action set's {actions} actions"),
            ));
        }
        Ok(ValidConfig(self))
    }
}

impl RunConfig {
    /// The learner's input length the task needs: the robot's sonars, plus the goal's code when
    /// `task = "goal"` codes it.
    pub fn n_inputs(&self) -> usize {
        let extra = if self.task == TaskKind::Goal { self.goal.extra_inputs() } else { 0 };
        self.env.robot.sonars.len() + extra
    }
}

/// `record.every` from a word: `off` → 0, `every` → 1, a number of steps → itself.
pub fn parse_record_every(value: &str) -> Option<u64> {
    match value {
        "off" => Some(0),
        "every" => Some(1),
        k => k.parse().ok(),
    }
}

impl RunConfig {
    /// Checks the learner's part alone (`[agent]` and the chosen learner's table), as a learner
    /// built outside a run needs: part of [`RunConfig::validate`].
    pub fn validate_learner(&self) -> Result<()> {
        self.agent.validate().map_err(|e| learn_field("agent", e))?;
        match self.learner {
            LearnerKind::Kohonen => Ok(()),
            LearnerKind::Grid => self.grid.validate(&self.agent).map_err(|e| learn_field("grid", e)),
            LearnerKind::Linear => self.linear.validate(&self.agent).map_err(|e| learn_field("linear", e)),
            LearnerKind::Grow => self.grow.validate(&self.agent).map_err(|e| learn_field("grow", e)),
        }
    }
}

/// A [`RunConfig`] that passed [`RunConfig::validate`]: what jobs and the loop take, so that a run
/// validates its configuration exactly once.
#[derive(Debug, Clone, PartialEq)]
pub struct ValidConfig(RunConfig);

impl ValidConfig {
    /// The configuration, for changing and validating again.
    pub fn into_inner(self) -> RunConfig {
        self.0
    }
}

impl Deref for ValidConfig {
    type Target = RunConfig;

    fn deref(&self) -> &RunConfig {
        &self.0
    }
}

/// The config keys that `train --live HOST:PORT` and Python's `live="HOST:PORT"` set:
/// `live.enabled = true`, and `live.address` and `live.port` where `text` gives them (`HOST:PORT`,
/// `[IPv6]:PORT`, `HOST` or `PORT`; empty: the configured address). A bad one is an error
/// naming `live.address` or `live.port` and the text.
pub fn live_keys(text: &str) -> Result<Vec<(&'static str, serde_json::Value)>> {
    let address = if text.is_empty() {
        LiveAddress::default()
    } else {
        text.parse::<LiveAddress>().map_err(|e| record_field("live", e))?
    };
    let mut keys = vec![("live.enabled", serde_json::Value::Bool(true))];
    if let Some(host) = address.host {
        keys.push(("live.address", serde_json::Value::String(host)));
    }
    if let Some(port) = address.port {
        keys.push(("live.port", serde_json::Value::from(port)));
    }
    Ok(keys)
}

/// `live.rate` from `train --live-rate`'s text: `realtime`, `max` or steps per second; a bad
/// one is an error naming `live.rate`.
pub fn parse_live_rate(text: &str) -> Result<LiveRate> {
    text.parse().map_err(|e| record_field("live", e))
}

/// A learning-core validation error, its field put under `table`.
fn learn_field(table: &str, err: LearnError) -> Error {
    match err {
        LearnError::InvalidConfig { field, value, reason } => {
            Error::invalid(&dotted(table, field), value, reason.to_owned())
        }
        other => Error::Learn(other),
    }
}

/// A simulator validation error, its field put under `table`.
fn sim_field(table: &str, err: SimError) -> Error {
    match err {
        SimError::Config { field, value, reason } => Error::invalid(&dotted(table, &field), value, reason),
        other => Error::Sim(other),
    }
}

/// A recorder validation error, its field put under `table`.
fn record_field(table: &str, err: RecordError) -> Error {
    match err {
        RecordError::InvalidConfig { field, value, reason } => {
            Error::invalid(&dotted(table, field), value, reason.to_owned())
        }
        other => Error::Record(other),
    }
}

/// A mapper validation error (its fields are already dotted: `map.resolution_m`).
fn map_field(err: MapError) -> Error {
    match err {
        MapError::Config { field, value, reason } => Error::invalid(&dotted("map", field), value, reason),
        other => Error::Map(other),
    }
}

/// `table.field`, unless `field` already starts with the table (or carries a `Type::` prefix).
fn dotted(table: &str, field: &str) -> String {
    let field = field.rsplit("::").next().unwrap_or(field);
    if field.starts_with(&format!("{table}.")) { field.to_owned() } else { format!("{table}.{field}") }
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
        let c = RunConfig::from_toml_str("[coding]\nrange_min_m = 0.2\n", "c.toml").unwrap();
        assert_eq!((c.coding.range_min_m, c.coding.range_max_m), (0.2, 2.5), "one key of a table");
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
    fn invalid_values_name_the_dotted_key_and_value() {
        let msg = RunConfig { steps: 0, ..RunConfig::default() }.validate().unwrap_err().to_string();
        assert!(msg.contains("`steps`"), "{msg}");
        let mut c = RunConfig::default();
        c.agent.n_inputs = 5;
        let msg = c.validate().unwrap_err().to_string();
        assert!(msg.contains("`agent.n_inputs` = 5"), "{msg}");
        let mut c = RunConfig::default();
        c.agent.gamma = 1.5;
        let msg = c.validate().unwrap_err().to_string();
        assert!(msg.contains("`agent.gamma` = 1.5"), "{msg}");
        let mut c = RunConfig::default();
        c.env.sonar.rays = 0;
        let msg = c.validate().unwrap_err().to_string();
        assert!(msg.contains("`env.sonar.rays` = 0"), "{msg}");
        let mut c = RunConfig::default();
        c.record.chunk_bytes = 1;
        let msg = c.validate().unwrap_err().to_string();
        assert!(msg.contains("`record.chunk_bytes` = 1"), "{msg}");
        let mut c = RunConfig::default();
        c.map.resolution_m = 0.0;
        let msg = c.validate().unwrap_err().to_string();
        assert!(msg.contains("`map.resolution_m` = 0"), "{msg}");
        let mut c = RunConfig::default();
        c.map.odometry.rot_per_m = -1.0;
        let msg = c.validate().unwrap_err().to_string();
        assert!(msg.contains("`map.odometry.rot_per_m` = -1"), "{msg}");
    }

    #[test]
    fn the_map_table_parses_with_defaults_for_missing_keys() {
        let c =
            RunConfig::from_toml_str("[map]\nenabled = true\n[map.odometry]\ntrans_per_m = 0.05\n", "c.toml")
                .unwrap();
        assert!(c.map.enabled);
        assert_eq!((c.map.resolution_m, c.map.odometry.trans_per_m), (0.05, 0.05));
        let err = RunConfig::from_toml_str("[map]\nresolution = 0.1\n", "c.toml").unwrap_err().to_string();
        assert!(err.starts_with("c.toml:2:") && err.contains("resolution"), "{err}");
    }

    #[test]
    fn live_validation_names_the_dotted_key() {
        let mut c = RunConfig::default();
        c.live.rate = sonarq_record::live::LiveRate::StepsPerSecond(-2.0);
        let msg = c.validate().unwrap_err().to_string();
        assert!(msg.contains("`live.rate` = -2"), "{msg}");
        let mut c = RunConfig::default();
        c.live.address = "no such host!".into();
        let msg = c.validate().unwrap_err().to_string();
        assert!(msg.contains("`live.address`"), "{msg}");
    }

    #[test]
    fn the_live_table_reads_words_numbers_and_rejects_unknown_keys() {
        let c = RunConfig::from_toml_str("[live]\nenabled = true\nport = 0\nrate = 25\n", "c.toml").unwrap();
        assert!(c.live.enabled && c.live.port == 0);
        assert_eq!(c.live.rate, sonarq_record::live::LiveRate::StepsPerSecond(25.0));
        let c = RunConfig::from_toml_str("[live]\nrate = \"max\"\n", "c.toml").unwrap();
        assert_eq!((c.live.rate, c.live.address.as_str()), (sonarq_record::live::LiveRate::Max, "127.0.0.1"));
        let err = RunConfig::from_toml_str("[live]\nrate = \"fast\"\n", "c.toml").unwrap_err().to_string();
        assert!(err.starts_with("c.toml:2:") && err.contains("fast"), "{err}");
        let err = RunConfig::from_toml_str("[live]\nprot = 1\n", "c.toml").unwrap_err().to_string();
        assert!(err.contains("prot"), "{err}");
        let err = RunConfig::from_toml_str("[live]\nport = 70000\n", "c.toml").unwrap_err().to_string();
        assert!(err.contains("70000"), "{err}");
    }
}
