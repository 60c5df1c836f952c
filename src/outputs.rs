//! A run's files: `agent.json`, `metrics.csv`, `summary.json`, `trajectory.png`, `learning.png`,
//! with `map.enabled` `map.yaml`, `map.pgm` and `map.png` (`run.mcap` is written during the
//! run). Every file is written atomically.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::Serialize;
use sonarq_io::write_atomic;
use sonarq_learn::{Learner, LearnerKind};
use sonarq_record::{LearningPoint, RecordStats, TrajectoryPlot, plot_learning, plot_trajectory};
use sonarq_sim::MetricsSummary;
use sonarq_sim::goal::GoalSummary;

use crate::behaviour::Behaviour;
use crate::config::RunConfig;
use crate::error::{Error, Result};
use crate::mapping::{MapOutcome, MapSummary};
use crate::outcome::RobotFigures;
use crate::run::{Mode, RunOutcome, WindowRow};
use crate::worlds::LoadedWorld;

/// File names inside a run folder.
pub mod files {
    /// The agent checkpoint.
    pub const AGENT: &str = "agent.json";
    /// One row per window.
    pub const METRICS: &str = "metrics.csv";
    /// The run's figures.
    pub const SUMMARY: &str = "summary.json";
    /// The path over the last part of the run.
    pub const TRAJECTORY: &str = "trajectory.png";
    /// The learning curve.
    pub const LEARNING: &str = "learning.png";
    /// The Foxglove-viewable log.
    pub const MCAP: &str = "run.mcap";
    /// The effective configuration.
    pub const CONFIG: &str = "config.toml";
    /// The map's metadata, as ROS `map_saver` writes it (`map.enabled`).
    pub const MAP_YAML: &str = "map.yaml";
    /// The map's trinary image, binary PGM (`map.enabled`).
    pub const MAP_PGM: &str = "map.pgm";
    /// The map with the true walls over it (`map.enabled`).
    pub const MAP_PNG: &str = "map.png";
    /// The stem of `map.yaml` and `map.pgm`.
    pub const MAP_STEM: &str = "map";

    /// The checkpoint of robot `i` (1, 2, ...) of a run of several robots (robot 0's is
    /// [`AGENT`]): `agent_robot_<i>.json`.
    pub fn robot_agent(i: usize) -> String {
        format!("agent_robot_{i}.json")
    }

    /// Every file of a fixed name a run may write (with [`robot_agent`]'s, what `--overwrite`
    /// removes before a new run: [`is_output`]).
    pub const ALL: [&str; 10] =
        [AGENT, METRICS, SUMMARY, TRAJECTORY, LEARNING, MCAP, CONFIG, MAP_YAML, MAP_PGM, MAP_PNG];

    /// Whether a file named `name` is one a run writes: one of [`ALL`] or a robot's checkpoint
    /// `agent_robot_<i>.json` (`i` ≥ 1, decimal digits only).
    pub fn is_output(name: &str) -> bool {
        ALL.contains(&name)
            || name
                .strip_prefix("agent_robot_")
                .and_then(|rest| rest.strip_suffix(".json"))
                .is_some_and(|i| !i.is_empty() && i.bytes().all(|b| b.is_ascii_digit()) && i != "0")
    }
}

/// `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// The version of sonarq that made the run.
    pub sonarq_version: &'static str,
    /// `train` or `eval`.
    pub mode: Mode,
    /// The world's name (several joined by ` + `).
    pub world: String,
    /// Where the world came from: `shipped:<name>`, a file's canonical path, a generator's
    /// `gen:<kind>:<seed>`, or a caller's label (several joined by ` + `).
    pub world_source: String,
    /// The run's seed.
    pub seed: u64,
    /// The learner: `kohonen`, `grid` or `linear`.
    pub learner: &'static str,
    /// Kohonen clusters N (null for the other learners).
    pub clusters: Option<usize>,
    /// The learner's size: Kohonen clusters, grid cells, or tile-coding features per action.
    pub states: usize,
    /// The policy the agent acted by in this run: its learning policy in `train`, `greedy` in
    /// `eval`.
    pub policy: &'static str,
    /// The policy the agent learned with (its `agent.policy`).
    pub trained_policy: &'static str,
    /// Policy steps planned.
    pub planned_steps: u64,
    /// Whole-run figures (`steps` is the number actually run).
    #[serde(flatten)]
    pub total: MetricsSummary,
    /// Figures of the final 10 % of the planned steps; null if the run stopped before them.
    pub last_window: Option<MetricsSummary>,
    /// What the robot did over the run: `wander`, `circle`, `stuck` or `unreliable` (see
    /// [`Behaviour`]).
    pub behaviour: Behaviour,
    /// Policy steps per wall-clock second (recovery moves not counted).
    pub steps_per_s: f64,
    /// Wall-clock seconds of the loop.
    pub wall_time_s: f64,
    /// Whether Ctrl-C (or a stop request) ended the run early.
    pub interrupted: bool,
    /// What `run.mcap` holds, if recording was on.
    pub record: Option<RecordStats>,
    /// Each world's name, source and whole-run figures (one entry for a one-world run).
    pub worlds: Vec<WorldFigures>,
    /// The map of the first world and its figures, if `map.enabled` (absent otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub map: Option<MapSummary>,
    /// The task: `wander` or `goal`.
    pub task: &'static str,
    /// The goal task's figures over every world, if `task = "goal"` (absent otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub goal: Option<GoalSummary>,
    /// Each robot's figures, in a run of several robots (`robots.count` > 1; the top-level
    /// figures then count every robot together); absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robots: Option<Vec<RobotFigures>>,
}

/// One world's part of a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WorldFigures {
    /// The world's name.
    pub name: String,
    /// Where it came from.
    pub source: String,
    /// Its figures.
    #[serde(flatten)]
    pub figures: MetricsSummary,
    /// What the robot did there.
    pub behaviour: Behaviour,
}

impl Summary {
    /// The summary of `outcome`, a run of `config` in `worlds`.
    pub fn new<L: Learner>(
        outcome: &RunOutcome<L>,
        config: &RunConfig,
        worlds: &[LoadedWorld],
        mode: Mode,
    ) -> Self {
        let steps = outcome.total.steps;
        let joined = |f: &dyn Fn(&LoadedWorld) -> String, sep: &str| {
            worlds.iter().map(f).collect::<Vec<_>>().join(sep)
        };
        Self {
            sonarq_version: crate::VERSION,
            mode,
            world: joined(&|w| w.world.name().to_owned(), " + "),
            world_source: joined(&|w| w.source.clone(), " + "),
            seed: config.seed,
            learner: outcome.agent.kind().name(),
            clusters: (outcome.agent.kind() == LearnerKind::Kohonen)
                .then(|| outcome.agent.agent_config().n_clusters),
            states: outcome.agent.size(),
            policy: match mode {
                Mode::Train => outcome.agent.agent_config().policy.name(),
                Mode::Eval => sonarq_learn::PolicyKind::Greedy.name(),
            },
            trained_policy: outcome.agent.agent_config().policy.name(),
            planned_steps: config.steps,
            total: outcome.total,
            last_window: outcome.last_window,
            behaviour: Behaviour::of(&outcome.total, outcome.last_window.as_ref()),
            steps_per_s: if outcome.wall_time_s > 0.0 { steps as f64 / outcome.wall_time_s } else { 0.0 },
            wall_time_s: outcome.wall_time_s,
            interrupted: outcome.interrupted,
            record: outcome.record_stats.clone(),
            worlds: worlds
                .iter()
                .zip(&outcome.per_world)
                .map(|(w, f)| WorldFigures {
                    name: w.world.name().to_owned(),
                    source: w.source.clone(),
                    figures: *f,
                    behaviour: Behaviour::of(f, None),
                })
                .collect(),
            map: outcome.map.as_ref().map(|m| m.summary.clone()),
            task: config.task.name(),
            goal: outcome.goal,
            robots: outcome.robots.clone(),
        }
    }

    /// The summary as pretty JSON.
    pub fn to_json(&self) -> String {
        let mut text = serde_json::to_string_pretty(self)
            .unwrap_or_else(|e| unreachable!("a summary of plain numbers always serialises: {e}"));
        text.push('\n');
        text
    }
}

/// The columns of `metrics.csv`, in order.
pub const METRICS_COLUMNS: [&str; 21] = [
    "window",
    "end_step",
    "steps",
    "distance_m",
    "failures",
    "collisions",
    "danger_zone",
    "mover_collisions",
    "external_resets",
    "recovery_moves",
    "escapes",
    "escape_resets",
    "escape_failures",
    "escape_moves",
    "mean_distance_between_failures_m",
    "coverage",
    "visited_cells",
    "free_cells",
    "failures_per_100m",
    "failures_per_1000_steps",
    "cumulative_distance_m",
];

/// The columns `metrics.csv` adds when the run maps.
pub const MAP_METRICS_COLUMNS: [&str; 3] =
    ["map_occupied_precision", "map_occupied_recall", "map_explored_free_fraction"];

/// `metrics.csv`: a header, then one row per window; [`MAP_METRICS_COLUMNS`] at the end when the
/// run mapped.
pub fn metrics_csv(windows: &[WindowRow]) -> String {
    let mapped = windows.iter().any(|w| w.map.is_some());
    let mut text = METRICS_COLUMNS.join(",");
    if mapped {
        text.push(',');
        text.push_str(&MAP_METRICS_COLUMNS.join(","));
    }
    text.push('\n');
    for w in windows {
        let f = &w.figures;
        let _ = writeln!(
            text,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}{}",
            w.window,
            w.end_step,
            f.steps,
            f.distance_m,
            f.failures,
            f.collisions,
            f.danger_zone,
            f.mover_collisions,
            f.external_resets,
            f.recovery_moves,
            f.escapes,
            f.escape_resets,
            f.escape_failures,
            f.escape_moves,
            f.mean_distance_between_failures_m,
            f.coverage,
            f.visited_cells,
            f.free_cells,
            f.failures_per_100m,
            f.failures_per_1000_steps,
            w.cumulative_distance_m,
            w.map.map_or_else(String::new, |m| format!(
                ",{},{},{}",
                m.map_occupied_precision, m.map_occupied_recall, m.map_explored_free_fraction
            ))
        );
    }
    text
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> Result<PathBuf> {
    let path = dir.join(name);
    write_atomic(&path, bytes).map_err(|source| Error::Io { path: path.clone(), source })?;
    Ok(path)
}

/// Writes every output of a run into `dir` (which must exist) and returns the summary.
pub fn write_outputs<L: Learner>(
    dir: &Path,
    outcome: &RunOutcome<L>,
    config: &RunConfig,
    worlds: &[LoadedWorld],
    mode: Mode,
) -> Result<Summary> {
    let summary = Summary::new(outcome, config, worlds, mode);
    // The figures show the world the run ended in.
    let world = &*worlds
        .get(outcome.last_world)
        .or(worlds.first())
        .ok_or_else(|| Error::invalid("worlds", 0, "a run needs at least one world"))?
        .world;
    if mode == Mode::Train {
        let context = config.training_context()?;
        outcome.agent.save_checkpoint_with(&dir.join(files::AGENT), Some(&context))?;
        for (i, agent) in outcome.robot_agents.iter().enumerate() {
            agent.save_checkpoint_with(&dir.join(files::robot_agent(i + 1)), Some(&context))?;
        }
    }
    write(dir, files::CONFIG, config.to_toml_string()?.as_bytes())?;
    write(dir, files::METRICS, metrics_csv(&outcome.windows).as_bytes())?;
    // A run of several robots parts their paths with non-finite points.
    let shown = outcome.trajectory.iter().filter(|p| p[0].is_finite()).count();
    let size = match summary.clusters {
        Some(n) => format!("{n} clusters"),
        None if summary.learner == "linear" => format!("linear, {} features", summary.states),
        None if summary.learner == "grow" => format!("{} clusters grown", summary.states),
        None => format!("{}, {} cells", summary.learner, summary.states),
    };
    let title =
        format!("{}: last {shown} steps, {} failures, {size}", world.name(), outcome.failure_points.len());
    let mover_paths: Vec<[f64; 4]> =
        world.movers().iter().flat_map(|m| m.legs().map(|(a, b)| [a[0], a[1], b[0], b[1]])).collect();
    let plot = TrajectoryPlot::new(world.segments(), &outcome.trajectory, &outcome.failure_points, &title)
        .with_mover_paths(&mover_paths);
    plot_trajectory(&dir.join(files::TRAJECTORY), &plot)?;
    let points: Vec<LearningPoint> = outcome
        .windows
        .iter()
        .map(|w| LearningPoint {
            distance_m: w.cumulative_distance_m,
            failures_per_100m: w.figures.failures_per_100m,
            m_per_failure: w.figures.mean_distance_between_failures_m,
        })
        .collect();
    let title = format!("{}: {} ({} seed {})", world.name(), mode_name(mode), summary.policy, config.seed);
    plot_learning(&dir.join(files::LEARNING), &points, &title)?;
    if let (Some(map), Some(first)) = (&outcome.map, worlds.first()) {
        write_map(dir, map, &first.world)?;
    }
    write(dir, files::SUMMARY, summary.to_json().as_bytes())?;
    Ok(summary)
}

/// `map.pgm`, `map.yaml` (ROS `map_saver`'s pair) and `map.png` (the true walls of `world`
/// over the map).
fn write_map(dir: &Path, map: &MapOutcome, world: &sonarq_sim::World) -> Result<()> {
    map.mapper.write_ros_map(dir, files::MAP_STEM)?;
    map.mapper.write_png(&dir.join(files::MAP_PNG), world.segments())?;
    Ok(())
}

fn mode_name(mode: Mode) -> &'static str {
    match mode {
        Mode::Train => "training",
        Mode::Eval => "evaluation",
    }
}
