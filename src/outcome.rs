//! What a run produces before it is written: per-window rows, progress reports and the whole
//! outcome. Its own module so that the loop (`run`) and its helpers (the tally, the
//! step log) share these types without importing each other.

use serde::Serialize;
use sonarq_learn::Agent;
use sonarq_record::RecordStats;
use sonarq_sim::MetricsSummary;
use sonarq_sim::goal::GoalSummary;

use crate::mapping::{MapOutcome, MapWindow};

/// The figures of one learning-curve window (one `metrics.csv` row).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WindowRow {
    /// 0-based window index.
    pub window: u64,
    /// Policy steps completed at the window's end.
    pub end_step: u64,
    /// Distance driven by policy actions since the run began, metres.
    pub cumulative_distance_m: f64,
    /// The window's own figures.
    #[serde(flatten)]
    pub figures: MetricsSummary,
    /// The map's figures at the window's end, when the run maps (`map.enabled`).
    #[serde(flatten)]
    pub map: Option<MapWindow>,
}

/// Progress reported to the caller once per window (and at the end); a run that serves a live
/// view reports once more at its start, with [`Progress::live_url`].
#[derive(Debug, Clone, PartialEq)]
pub struct Progress {
    /// Policy steps done.
    pub step: u64,
    /// Policy steps planned.
    pub total: u64,
    /// Failures so far.
    pub failures: u64,
    /// Metres per failure in the latest window (NaN in the live view's start report).
    pub window_m_per_failure: f64,
    /// The live view's URL (`ws://127.0.0.1:8765`) in the start report of a run that serves one;
    /// `None` in every other report.
    pub live_url: Option<String>,
}

impl Progress {
    /// The start report of a run of `total` steps whose live view is at `url`.
    pub fn live(url: &str, total: u64) -> Self {
        Self { step: 0, total, failures: 0, window_m_per_failure: f64::NAN, live_url: Some(url.to_owned()) }
    }

    /// The line to show a user when this report announces a live view:
    /// `live view: ws://127.0.0.1:8765 (in Foxglove: Open connection)`.
    pub fn live_notice(&self) -> Option<String> {
        self.live_url.as_ref().map(|url| format!("live view: {url} (in Foxglove: Open connection)"))
    }
}

/// One robot's whole-run figures in a run of several robots (`summary.json`'s `robots` list).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RobotFigures {
    /// The robot's index (its step order).
    pub robot: usize,
    /// Its figures, as a one-robot run counts them.
    #[serde(flatten)]
    pub figures: MetricsSummary,
    /// Its failures from running into another robot (part of `collisions`).
    pub robot_collisions: u64,
}

/// Everything a finished (or interrupted) run produced, before it is written to disk.
///
/// `L` is the learner (the paper's Kohonen [`Agent`] by default).
#[derive(Debug, Clone)]
pub struct RunOutcome<L = Agent> {
    /// The learner after the run.
    pub agent: L,
    /// Whole-run figures.
    pub total: MetricsSummary,
    /// Figures of the final 10 % of the planned steps (`None` if the run stopped before them).
    pub last_window: Option<MetricsSummary>,
    /// Whole-run figures of each world, in the order given.
    pub per_world: Vec<MetricsSummary>,
    /// The world the run ended in (its index).
    pub last_world: usize,
    /// One row per completed (or final partial) window.
    pub windows: Vec<WindowRow>,
    /// The robot centre over the last `trajectory_steps` steps (those in the last world).
    pub trajectory: Vec<[f64; 2]>,
    /// Where failures happened within those steps.
    pub failure_points: Vec<[f64; 2]>,
    /// Wall-clock seconds spent in the loop.
    pub wall_time_s: f64,
    /// Whether the stop flag ended the run early.
    pub interrupted: bool,
    /// What the MCAP recorder wrote, if recording was on.
    pub record_stats: Option<RecordStats>,
    /// The map of the first world and its figures, if `map.enabled`.
    pub map: Option<MapOutcome>,
    /// The goal task's figures over every world, if `task = "goal"`.
    pub goal: Option<GoalSummary>,
    /// Each robot's figures, in a run of several robots (`robots.count` > 1; the fields above
    /// then count every robot together).
    pub robots: Option<Vec<RobotFigures>>,
    /// The learners of robots 1, 2, ... in a run of several robots (`agent` is robot 0's).
    pub robot_agents: Vec<L>,
}

impl<L> RunOutcome<L> {
    /// The same outcome with the learner converted (e.g. into an `AnyLearner`).
    pub fn map_agent<M>(self, f: impl Fn(L) -> M) -> RunOutcome<M> {
        RunOutcome {
            robot_agents: self.robot_agents.into_iter().map(&f).collect(),
            agent: f(self.agent),
            total: self.total,
            last_window: self.last_window,
            per_world: self.per_world,
            last_world: self.last_world,
            windows: self.windows,
            trajectory: self.trajectory,
            failure_points: self.failure_points,
            wall_time_s: self.wall_time_s,
            interrupted: self.interrupted,
            record_stats: self.record_stats,
            map: self.map,
            goal: self.goal,
            robots: self.robots,
        }
    }
}
