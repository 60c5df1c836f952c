//! The flags `train` and `eval` share, and how they become configuration layers.
//!
//! Every flag that sets a parameter is a short form of one dotted config key ([`FLAG_KEYS`]);
//! `--set KEY=VALUE` reaches every other key. Flags are layered over the `--config` file, so the
//! same key means the same thing from a file, a flag and Python.

use std::path::PathBuf;

use clap::Args;
use serde_json::{Value, json};
use sonarq::config::{ConfigLayers, live_keys, parse_record_every};
use sonarq::learn::{LearnerKind, PolicyKind};
use sonarq::record::live::LiveRate;
use sonarq::sim::{ROBOT_PRESETS, RobotConfig};
use sonarq::worlds::DEFAULT_WORLD;

/// Each parameter flag and the config key it sets.
pub const FLAG_KEYS: [(&str, &str); 16] = [
    ("--steps", "steps"),
    ("--seed", "seed"),
    ("--window", "window"),
    ("--trajectory-steps", "trajectory_steps"),
    ("--clusters", "agent.n_clusters"),
    ("--policy", "agent.policy"),
    ("--learner", "learner"),
    ("--robot", "env.robot.preset"),
    ("--record", "record.every"),
    ("--map", "map.enabled"),
    ("--live", "live.enabled"),
    ("--live-rate", "live.rate"),
    ("--task", "task"),
    ("--coordination", "goal.coordination"),
    ("--guidance", "goal.task.guidance"),
    ("--robots", "robots.count"),
];

/// Flags common to `train` and `eval`. Parameter flags override the config file.
#[derive(Debug, Clone, Args)]
#[expect(clippy::struct_excessive_bools, reason = "clap switches, each independent of the others")]
pub struct RunArgs {
    /// The worlds to run in (repeatable).
    #[arg(
        long,
        default_value = DEFAULT_WORLD,
        value_name = "PATH|NAME|gen:KIND:SEED",
        help = "World: a file (.toml, .wld, .map, ROS .yaml), a shipped world's name \
                (corridor, l_corridor, t_junction, ring, office, pillar_hall, zigzag), or a \
                generated world gen:<kind>:<seed>[:key=value...] (kinds maze, rooms, hall, \
                network; gen:<kind>:<a>..<b> is seeds a to b-1); repeat it to train over \
                several worlds in turn ([worlds] switch_every)"
    )]
    pub world: Vec<String>,
    /// A named bundle of keys under the config file and the flags (which override it).
    #[arg(
        long,
        value_name = "NAME",
        help = "Preset under --config and the flags (which override it): wander (the beyond-the-paper \
                wanderer: a turn-in-place action, reward terms, log coding, ε decay, restarts, the \
                failure-loop escape) or goal (task goal: wander's avoider without restarts, arbitrated \
                with a turn-to-goal rule on a planner's guidance); --print-config shows every key it sets"
    )]
    pub preset: Option<String>,
    /// TOML file with any agent, robot, sonar and run parameters (see `--print-config`).
    #[arg(long, value_name = "FILE.toml")]
    pub config: Option<PathBuf>,
    /// Policy steps to run [default: 100000, i.e. about 10 km at 0.10 m per step].
    #[arg(long, value_name = "N")]
    pub steps: Option<u64>,
    /// Seed of every random stream; the same seed gives the same run, bit for bit [default: 0].
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
    /// Kohonen clusters N (discrete states), `agent.n_clusters` [default: 30].
    #[arg(long, value_name = "N")]
    pub clusters: Option<u64>,
    /// Learning policy, `agent.policy`.
    #[arg(
        long,
        value_name = "NAME",
        value_parser = parse_policy,
        help = "Learning policy (agent.policy): greedy (the paper's), epsilon_greedy or softmax [default: greedy]"
    )]
    pub policy: Option<String>,
    /// The learner, `learner`.
    #[arg(
        long,
        value_name = "NAME",
        value_parser = parse_learner,
        help = "Learner: kohonen (the paper's), grid (tabular Q(lambda) over [grid] bins per sonar), \
                linear (linear Q(lambda) over [linear] tile coding) or grow (Kohonen clusters grown on \
                demand, [grow] max_clusters, threshold) [default: kohonen]"
    )]
    pub learner: Option<String>,
    /// The task, `task`.
    #[arg(
        long,
        value_name = "NAME",
        value_parser = ["wander", "goal"],
        help = "Task (task): wander (the paper's obstacle avoidance) or goal (reach goal after goal, \
                [goal] table; summary.json gains `goal`) [default: wander]"
    )]
    pub task: Option<String>,
    /// How goal seeking is coordinated with avoidance, `goal.coordination`.
    #[arg(
        long,
        value_name = "NAME",
        value_parser = ["coded", "arbitrated"],
        help = "Goal coordination (goal.coordination): coded (one learner over sonars + the goal's \
                coarse code) or arbitrated (learned avoider near obstacles, turn-to-goal rule \
                elsewhere) [default: coded]"
    )]
    pub coordination: Option<String>,
    /// What the robot senses of its goal, `goal.task.guidance`.
    #[arg(
        long,
        value_name = "NAME",
        value_parser = ["direct", "planned"],
        help = "Goal guidance (goal.task.guidance): direct (the goal's distance and bearing) or planned \
                (the path distance and the bearing of a point 1 m down a planned path through the \
                middle of corridors) [default: direct]"
    )]
    pub guidance: Option<String>,
    /// Robot preset, `env.robot.preset`.
    #[arg(
        long,
        value_name = "NAME",
        value_parser = parse_robot,
        help = "Robot preset (env.robot.preset): p2dx (Pioneer 2-DX, 8 front sonars) or disc (0.25 m radius) [default: p2dx]"
    )]
    pub robot: Option<String>,
    /// Robots in the world (robots.count), each with its own learner; K > 1 adds summary.json's
    /// `robots` (one entry per robot) and `agent_robot_<i>.json` checkpoints, and writes no
    /// run.mcap yet [default: 1].
    #[arg(long, value_name = "K")]
    pub robots: Option<usize>,
    /// Steps per learning-curve window (one metrics.csv row) [default: 1000].
    #[arg(long, value_name = "N")]
    pub window: Option<u64>,
    /// Final steps drawn in trajectory.png, 0 for the whole run [default: 3000].
    #[arg(long, value_name = "N")]
    pub trajectory_steps: Option<u64>,
    /// MCAP recording of run.mcap (record.every): off, every (each step) or K (every K-th step)
    /// [default: every 10].
    #[arg(long, value_name = "off|every|K", value_parser = parse_record)]
    pub record: Option<u64>,
    /// Build an occupancy-grid map of the (first) world from the sonars (map.enabled):
    /// `map.yaml` + `map.pgm` (ROS `map_server`), `map.png`, and summary.json's `map` figures.
    #[arg(long)]
    pub map: bool,
    /// Serve a live view over the Foxglove WebSocket protocol (live.enabled).
    #[arg(
        long,
        value_name = "HOST:PORT",
        num_args = 0..=1,
        default_missing_value = "",
        value_parser = parse_live,
        help = "Serve the run live over the Foxglove WebSocket protocol (live.enabled): in Foxglove, \
                Open connection → ws://127.0.0.1:8765 and watch the robot learn; the same topics \
                as run.mcap, the scene re-sent to late viewers. An address sets live.address and \
                live.port (e.g. --live 0.0.0.0:9000; port 0 picks a free one, printed at start)"
    )]
    pub live: Option<LiveKeys>,
    /// How fast a live run goes (live.rate).
    #[arg(
        long,
        value_name = "realtime|max|N",
        value_parser = parse_live_rate,
        help = "How fast a --live run goes (live.rate): realtime (10 steps a second, the log's clock), \
                N steps a second, or max (unpaced); at most 30 steps a second are shown \
                [default: realtime]"
    )]
    pub live_rate: Option<LiveRate>,
    /// Any config key, as KEY=VALUE with a TOML value (e.g. `--set agent.eta=0.02 --set
    /// env.sonar.dropout_prob=0.05`); repeatable, applied after the other flags.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Output folder (default: a fresh `runs/WORLD-SEED-UTCTIME` folder).
    #[arg(
        long,
        value_name = "DIR",
        help = "Output folder [default: a fresh runs/<world>-<seed>-<UTC time>/]"
    )]
    pub out: Option<PathBuf>,
    /// Replace the files of an earlier run in --out (otherwise a non-empty folder is refused).
    #[arg(long)]
    pub overwrite: bool,
    /// Print nothing but errors.
    #[arg(long, short)]
    pub quiet: bool,
    /// Print the effective configuration as TOML and exit.
    #[arg(long)]
    pub print_config: bool,
}

impl RunArgs {
    /// The `--preset` (if any), the `--config` file (if any), then every parameter flag, then
    /// `--set`, as layers.
    pub fn layers(&self) -> anyhow::Result<ConfigLayers> {
        let mut layers = ConfigLayers::new();
        if let Some(name) = &self.preset {
            layers.add_preset(name)?;
        }
        if let Some(path) = &self.config {
            layers.add_file(path)?;
        }
        for (flag, key, value) in self.flag_values() {
            layers.set(key, value, flag)?;
        }
        for assignment in &self.set {
            layers.set_assignment(assignment, "--set")?;
        }
        Ok(layers)
    }

    /// The parameter flags given, with the keys they set and their values (`--live HOST:PORT`
    /// also sets `live.address` and `live.port`).
    fn flag_values(&self) -> Vec<(&'static str, &'static str, Value)> {
        let mut v = Vec::new();
        let mut push = |flag: &'static str, value: Option<Value>| {
            if let Some(value) = value {
                let key = FLAG_KEYS.iter().find(|(f, _)| *f == flag).map_or(flag, |(_, k)| *k);
                v.push((flag, key, value));
            }
        };
        push("--steps", self.steps.map(|x| json!(x)));
        push("--seed", self.seed.map(|x| json!(x)));
        push("--window", self.window.map(|x| json!(x)));
        push("--trajectory-steps", self.trajectory_steps.map(|x| json!(x)));
        push("--clusters", self.clusters.map(|x| json!(x)));
        push("--policy", self.policy.clone().map(Value::String));
        push("--learner", self.learner.clone().map(Value::String));
        push("--task", self.task.clone().map(Value::String));
        push("--coordination", self.coordination.clone().map(Value::String));
        push("--guidance", self.guidance.clone().map(Value::String));
        push("--robot", self.robot.clone().map(Value::String));
        push("--robots", self.robots.map(|x| json!(x)));
        push("--record", self.record.map(|x| json!(x)));
        push("--map", self.map.then_some(Value::Bool(true)));
        push("--live-rate", self.live_rate.map(|r| json!(r)));
        if let Some(LiveKeys(keys)) = &self.live {
            v.extend(keys.iter().map(|(key, value)| ("--live", *key, value.clone())));
        }
        v
    }
}

/// Parses `--record`: `off` → 0, `every` → 1, `K` → K.
pub fn parse_record(value: &str) -> Result<u64, String> {
    parse_record_every(value)
        .ok_or_else(|| format!("expected off, every or a number of steps, got {value:?}"))
}

/// Parses `--live`'s optional `HOST:PORT`, `HOST` or `PORT` into the keys it sets.
fn parse_live(value: &str) -> Result<LiveKeys, String> {
    live_keys(value).map(LiveKeys).map_err(|e| e.to_string())
}

/// Parses `--live-rate`: `realtime`, `max` or steps per second.
fn parse_live_rate(value: &str) -> Result<LiveRate, String> {
    sonarq::config::parse_live_rate(value).map_err(|e| e.to_string())
}

/// The config keys `--live [HOST:PORT]` sets, and their values.
#[derive(Debug, Clone, PartialEq)]
pub struct LiveKeys(pub Vec<(&'static str, Value)>);

/// Parses `--policy` into its canonical name.
fn parse_policy(name: &str) -> Result<String, String> {
    PolicyKind::from_name(name).map(|p| p.name().to_owned()).map_err(|e| e.to_string())
}

/// Parses `--learner` into its canonical name.
fn parse_learner(name: &str) -> Result<String, String> {
    LearnerKind::from_name(name).map(|k| k.name().to_owned()).map_err(|e| e.to_string())
}

/// Checks `--robot` names a preset.
fn parse_robot(name: &str) -> Result<String, String> {
    RobotConfig::preset(name)
        .map(|_| name.to_owned())
        .map_err(|_| format!("unknown robot preset {name:?} (known presets: {})", ROBOT_PRESETS.join(", ")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_flag_key_is_a_config_key() {
        let defaults = serde_json::to_value(sonarq::RunConfig::default()).unwrap();
        for (flag, key) in FLAG_KEYS {
            let key = key.replace(".preset", "");
            let found = key.split('.').try_fold(&defaults, |v, part| v.get(part));
            assert!(found.is_some(), "{flag} sets {key}, which --print-config does not have");
        }
    }

    #[test]
    fn record_values() {
        assert_eq!(parse_record("off"), Ok(0));
        assert_eq!(parse_record("every"), Ok(1));
        assert_eq!(parse_record("25"), Ok(25));
        assert!(parse_record("sometimes").unwrap_err().contains("sometimes"));
    }
}
