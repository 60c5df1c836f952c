//! The training and evaluation loop of DESIGN.md: policy steps, and after each failure the
//! agent's failure update followed by the simulator's recovery (no external restart).

use std::collections::VecDeque;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use serde::Serialize;
use sonarq_learn::{Agent, Learner};
use sonarq_record::live::LiveView;
use sonarq_record::{Event, EventKind, RecordStats, Recorder, StepRecord};
use sonarq_sim::{ChaCha8Rng, Env, MetricsSummary, RunMetrics, World, env_rng};

use crate::config::{RunConfig, ValidConfig};
use crate::error::Result;
use crate::scene::{ray_ranges, scene_info};

/// Whether the agent learns (`train`) or acts greedily without learning (`eval`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// `Learner::step` / `Learner::fail`: act, then learn.
    Train,
    /// `Learner::act`: greedy, no learning, no random draws.
    Eval,
}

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
    /// Metres per failure in the latest window (NaN in the start report).
    pub window_m_per_failure: f64,
    /// The live view's URL (`ws://127.0.0.1:8765`) in the start report of a run that serves one;
    /// `None` in every other report.
    pub live_url: Option<String>,
}

impl Progress {
    /// The line to show a user when this report announces a live view:
    /// `live view: ws://127.0.0.1:8765 (open Foxglove → Open connection)`.
    pub fn live_notice(&self) -> Option<String> {
        self.live_url.as_ref().map(|url| format!("live view: {url} (open Foxglove → Open connection)"))
    }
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
    /// One row per completed (or final partial) window.
    pub windows: Vec<WindowRow>,
    /// The robot centre over the last `trajectory_steps` steps.
    pub trajectory: Vec<[f64; 2]>,
    /// Where failures happened within those steps.
    pub failure_points: Vec<[f64; 2]>,
    /// Wall-clock seconds spent in the loop.
    pub wall_time_s: f64,
    /// Whether the stop flag ended the run early.
    pub interrupted: bool,
    /// What the MCAP recorder wrote, if recording was on.
    pub record_stats: Option<RecordStats>,
}

impl<L> RunOutcome<L> {
    /// The same outcome with the learner converted (e.g. into an `AnyLearner`).
    pub fn map_agent<M>(self, f: impl FnOnce(L) -> M) -> RunOutcome<M> {
        RunOutcome {
            agent: f(self.agent),
            total: self.total,
            last_window: self.last_window,
            windows: self.windows,
            trajectory: self.trajectory,
            failure_points: self.failure_points,
            wall_time_s: self.wall_time_s,
            interrupted: self.interrupted,
            record_stats: self.record_stats,
        }
    }
}

/// The simulator's RNG for a run with `seed`: stream 1 of the seed, so that it never shares
/// numbers with the agent's stream 0.
pub fn sim_rng(seed: u64) -> ChaCha8Rng {
    env_rng(seed, 1)
}

/// Runs `config.steps` policy steps of `agent` (any [`Learner`]) in `world`.
///
/// Generic, so each learner gets its own compiled loop (no dynamic dispatch per step).
/// `mcap_path` turns recording on (with `config.record`); `config.live` serves the live view
/// (whether or not the run is recorded; it paces the loop to `live.rate`); `stop` is polled every
/// step (Ctrl-C); `progress` is called after every window, and first with the live view's URL.
pub fn run<L: Learner>(
    world: &Arc<World>,
    config: &ValidConfig,
    mut agent: L,
    mode: Mode,
    mcap_path: Option<&Path>,
    stop: &AtomicBool,
    progress: &mut dyn FnMut(&Progress),
) -> Result<RunOutcome<L>> {
    let mut env = Env::with_rng(Arc::clone(world), config.env.clone(), sim_rng(config.seed))?;
    let coder = config.coding;
    let mut logs = Logs::start(config, &scene_info(&env), mcap_path)?;
    if let Some(url) = logs.live.as_ref().map(|v| v.url().to_owned()) {
        progress(&Progress {
            step: 0,
            total: config.steps,
            failures: 0,
            window_m_per_failure: f64::NAN,
            live_url: Some(url),
        });
    }
    let mut loop_state = LoopState::new(world, config);
    let mut x = coder.code(env.readings())?;
    // The reward of the previous action, which `step` learns from (0 after a failure's update).
    let mut reward = 0.0;
    let mut rays = Vec::new();
    let mut sensed = Vec::new();
    let started = Instant::now();
    let mut interrupted = false;
    for step in 0..config.steps {
        logs.pace(step, stop);
        if stop.load(Ordering::Relaxed) {
            interrupted = true;
            break;
        }
        let d = match mode {
            Mode::Train => agent.step(&x, reward)?,
            Mode::Eval => agent.act(&x)?,
        };
        let (action, cluster, td_error) = (d.action, d.cluster, d.td_error);
        let (recorded, shown) = logs.wants(step);
        let captured = recorded || shown;
        // `/agent` carries the readings this step's action was chosen from.
        sensed.clear();
        if captured {
            sensed.extend_from_slice(env.readings());
        }
        let outcome = env.step(action)?;
        let pose = env.pose();
        loop_state.record_step(step, &outcome, pose);
        if logs.is_on() {
            // Every step feeds `/robot/path`; only recorded or shown steps carry the sonar rays.
            if captured {
                ray_ranges(&env, &mut rays);
            } else {
                rays.clear();
            }
            let rec = StepRecord {
                step,
                pose: [pose.x, pose.y, pose.theta],
                ray_ranges: &rays,
                readings_m: &sensed,
                x: if captured { &x } else { &[] },
                cluster,
                action,
                td_error,
                q_row: agent.q_row(cluster),
                reward: outcome.reward,
            };
            logs.step(&rec, shown)?;
        }
        reward = outcome.reward;
        coder.code_into(env.readings(), &mut x)?;
        if outcome.failure {
            if mode == Mode::Train {
                agent.fail(&x, outcome.reward)?;
            }
            reward = 0.0;
            let recovery = env.recover()?;
            loop_state.record_recovery(&recovery, env.pose());
            coder.code_into(env.readings(), &mut x)?;
            if logs.is_on() {
                // The simulator reports only where the recovery left the robot.
                let p = env.pose();
                logs.failure(step, [p.x, p.y, p.theta], &failure_events(step, &outcome, &recovery))?;
            }
        }
        if let Some(row) = loop_state.end_of_step(step) {
            logs.metrics(&row)?;
            progress(&loop_state.progress(step + 1, &row));
        }
    }
    if let Some(row) = loop_state.flush_partial_window() {
        logs.metrics(&row)?;
        progress(&loop_state.progress(loop_state.total.summary().steps, &row));
    }
    let record_stats = logs.finish()?;
    Ok(loop_state.finish(agent, started.elapsed().as_secs_f64(), interrupted, record_stats))
}

/// Where the loop's steps go besides its own figures: the MCAP file and the live view, each
/// optional and independent (two message builders: the file keeps `record.every`'s steps, the
/// view its throttle's).
struct Logs {
    file: Option<Recorder>,
    live: Option<LiveView>,
}

impl Logs {
    /// Starts the live view (first: a taken port fails before any file is written), then the
    /// file at `mcap_path` if recording is on.
    fn start(config: &RunConfig, scene: &sonarq_record::SceneInfo, mcap_path: Option<&Path>) -> Result<Self> {
        let live = LiveView::start_if_enabled(&config.live, &config.record, scene)?;
        let file = match mcap_path {
            Some(path) => Recorder::create_if_enabled(path, &config.record, scene)?,
            None => None,
        };
        Ok(Self { file, live })
    }

    /// Whether anything is logged.
    fn is_on(&self) -> bool {
        self.file.is_some() || self.live.is_some()
    }

    /// Holds the loop to the live view's rate (returns early once `stop` is set).
    fn pace(&mut self, step: u64, stop: &AtomicBool) {
        if let Some(live) = self.live.as_mut() {
            live.pace(step, stop);
        }
    }

    /// Whether policy step `step` is (recorded in the file, shown live): decided before the
    /// step, so that its readings are kept only when wanted.
    fn wants(&mut self, step: u64) -> (bool, bool) {
        let recorded = self.file.as_ref().is_some_and(|f| f.config().records(step));
        (recorded, self.live.as_mut().is_some_and(|l| l.wants(step)))
    }

    /// One policy step, to both (each reads the rays only of the steps it takes).
    fn step(&mut self, rec: &StepRecord<'_>, shown: bool) -> Result<()> {
        if let Some(file) = self.file.as_mut() {
            file.record_step(rec)?;
        }
        if let Some(live) = self.live.as_mut() {
            live.step(rec, shown)?;
        }
        Ok(())
    }

    /// A failure at `step`: where the recovery left the robot, and the events.
    fn failure(&mut self, step: u64, pose: [f64; 3], events: &[Event]) -> Result<()> {
        if let Some(file) = self.file.as_mut() {
            file.record_recovery(step, &[pose])?;
            for event in events {
                file.record_event(event)?;
            }
        }
        if let Some(live) = self.live.as_mut() {
            live.recovery(step, &[pose])?;
            for event in events {
                live.event(event)?;
            }
        }
        Ok(())
    }

    /// One window's row, at the time of the window's last step.
    fn metrics(&mut self, row: &WindowRow) -> Result<()> {
        let last_step = row.end_step.saturating_sub(1);
        if let Some(file) = self.file.as_mut() {
            file.record_metrics(last_step, row)?;
        }
        if let Some(live) = self.live.as_mut() {
            live.metrics(last_step, row)?;
        }
        Ok(())
    }

    /// Finishes the file and stops the live view; what the file holds.
    fn finish(self) -> Result<Option<RecordStats>> {
        let Self { file, live } = self;
        let stats = file.map(Recorder::finish).transpose();
        let stopped = live.map(LiveView::finish).transpose();
        let stats = stats?;
        stopped?;
        Ok(stats)
    }
}

/// The recorder's events for one failure and the recovery after it (the recorder writes the
/// step and what each kind means).
fn failure_events(
    step: u64,
    outcome: &sonarq_sim::StepOutcome,
    recovery: &sonarq_sim::RecoveryOutcome,
) -> [Event; 2] {
    let moves = u32::try_from(recovery.moves).unwrap_or(u32::MAX);
    let after = if recovery.external_reset {
        EventKind::ExternalReset { moves }
    } else {
        EventKind::Recovery { moves }
    };
    [
        Event {
            step,
            kind: EventKind::Failure { bumped: outcome.bumped, danger: outcome.danger },
            detail: String::new(),
        },
        Event { step, kind: after, detail: String::new() },
    ]
}

/// The loop's bookkeeping: whole-run, window and tail metrics and the trajectory tail.
struct LoopState {
    planned: u64,
    window_len: u64,
    tail_start: u64,
    trajectory_len: usize,
    total: RunMetrics,
    window: RunMetrics,
    tail: RunMetrics,
    windows: Vec<WindowRow>,
    trajectory: VecDeque<([f64; 2], bool)>,
}

impl LoopState {
    fn new(world: &Arc<World>, config: &RunConfig) -> Self {
        let trajectory_len = match config.trajectory_steps {
            0 => config.steps,
            n => n.min(config.steps),
        };
        Self {
            planned: config.steps,
            window_len: config.window,
            tail_start: config.steps - config.steps / 10,
            trajectory_len: usize::try_from(trajectory_len).unwrap_or(usize::MAX),
            total: RunMetrics::new(Arc::clone(world)),
            window: RunMetrics::new(Arc::clone(world)),
            tail: RunMetrics::new(Arc::clone(world)),
            windows: Vec::new(),
            trajectory: VecDeque::new(),
        }
    }

    fn record_step(&mut self, step: u64, outcome: &sonarq_sim::StepOutcome, pose: sonarq_sim::Pose) {
        self.total.record_step(outcome, pose);
        self.window.record_step(outcome, pose);
        if step >= self.tail_start {
            self.tail.record_step(outcome, pose);
        }
        if self.trajectory.len() == self.trajectory_len {
            self.trajectory.pop_front();
        }
        self.trajectory.push_back(([pose.x, pose.y], outcome.failure));
    }

    fn record_recovery(&mut self, recovery: &sonarq_sim::RecoveryOutcome, pose: sonarq_sim::Pose) {
        self.total.record_recovery(recovery, pose);
        self.window.record_recovery(recovery, pose);
        if self.tail.summary().steps > 0 {
            self.tail.record_recovery(recovery, pose);
        }
    }

    /// Closes the window if `step` was its last step.
    fn end_of_step(&mut self, step: u64) -> Option<WindowRow> {
        (step + 1).is_multiple_of(self.window_len).then(|| self.close_window(step + 1))
    }

    fn flush_partial_window(&mut self) -> Option<WindowRow> {
        let steps = self.window.summary().steps;
        (steps > 0).then(|| self.close_window(self.total.summary().steps))
    }

    fn close_window(&mut self, end_step: u64) -> WindowRow {
        let figures = self.window.summary();
        self.window.clear();
        let row = WindowRow {
            window: self.windows.len() as u64,
            end_step,
            cumulative_distance_m: self.total.summary().distance_m,
            figures,
        };
        self.windows.push(row);
        row
    }

    fn progress(&self, step: u64, row: &WindowRow) -> Progress {
        Progress {
            step,
            total: self.planned,
            failures: self.total.summary().failures,
            window_m_per_failure: row.figures.mean_distance_between_failures_m,
            live_url: None,
        }
    }

    fn finish<L>(
        self,
        agent: L,
        wall_time_s: f64,
        interrupted: bool,
        record_stats: Option<RecordStats>,
    ) -> RunOutcome<L> {
        let tail = self.tail.summary();
        RunOutcome {
            agent,
            total: self.total.summary(),
            last_window: (tail.steps > 0).then_some(tail),
            windows: self.windows,
            trajectory: self.trajectory.iter().map(|(p, _)| *p).collect(),
            failure_points: self.trajectory.iter().filter(|(_, f)| *f).map(|(p, _)| *p).collect(),
            wall_time_s,
            interrupted,
            record_stats,
        }
    }
}
