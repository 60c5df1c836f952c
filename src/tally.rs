//! The loop's bookkeeping: whole-run, window, tail and per-world metrics, the learning-curve
//! rows and the trajectory tail.

use std::collections::VecDeque;
use std::sync::Arc;

use sonarq_record::RecordStats;
use sonarq_sim::{Pose, RecoveryOutcome, RunMetrics, StepOutcome, World};

use crate::config::RunConfig;
use crate::error::Result;
use crate::mapping::{MapWindow, RunMap};
use crate::outcome::{Progress, RunOutcome, WindowRow};

/// The figures of a run as it goes: every accumulator counts towards the world the robot is in.
pub(crate) struct Tally {
    planned: u64,
    window_len: u64,
    tail_start: u64,
    trajectory_len: usize,
    total: RunMetrics,
    window: RunMetrics,
    tail: RunMetrics,
    per_world: Vec<RunMetrics>,
    current: usize,
    windows: Vec<WindowRow>,
    /// Recent positions: point, whether the step failed, and the world index.
    trajectory: VecDeque<([f64; 2], bool, usize)>,
}

impl Tally {
    /// Nothing counted yet, over `worlds` (the robot starts in the first).
    pub(crate) fn new(worlds: &[Arc<World>], config: &RunConfig) -> Self {
        let trajectory_len = match config.trajectory_steps {
            0 => config.steps,
            n => n.min(config.steps),
        };
        Self {
            planned: config.steps,
            window_len: config.window,
            tail_start: config.steps - config.steps / 10,
            trajectory_len: usize::try_from(trajectory_len).unwrap_or(usize::MAX),
            total: RunMetrics::over(worlds),
            window: RunMetrics::over(worlds),
            tail: RunMetrics::over(worlds),
            per_world: worlds.iter().map(|w| RunMetrics::new(Arc::clone(w))).collect(),
            current: 0,
            windows: Vec::new(),
            trajectory: VecDeque::new(),
        }
    }

    /// From now on the robot is in world `index`.
    pub(crate) fn select(&mut self, index: usize) {
        self.current = index;
        self.total.select(index);
        self.window.select(index);
        self.tail.select(index);
    }

    /// Counts policy step `step`, which ended at `pose`.
    pub(crate) fn record_step(&mut self, step: u64, outcome: &StepOutcome, pose: Pose) {
        self.total.record_step(outcome, pose);
        self.window.record_step(outcome, pose);
        if step >= self.tail_start {
            self.tail.record_step(outcome, pose);
        }
        if let Some(w) = self.per_world.get_mut(self.current) {
            w.record_step(outcome, pose);
        }
        if self.trajectory.len() == self.trajectory_len {
            self.trajectory.pop_front();
        }
        self.trajectory.push_back(([pose.x, pose.y], outcome.failure, self.current));
    }

    /// Counts a recovery that ended at `pose`.
    pub(crate) fn record_recovery(&mut self, recovery: &RecoveryOutcome, pose: Pose) {
        self.total.record_recovery(recovery, pose);
        self.window.record_recovery(recovery, pose);
        if self.tail.summary().steps > 0 {
            self.tail.record_recovery(recovery, pose);
        }
        if let Some(w) = self.per_world.get_mut(self.current) {
            w.record_recovery(recovery, pose);
        }
    }

    /// Closes the window if `step` was its last step, with the map's figures (if it maps).
    pub(crate) fn end_of_step(&mut self, step: u64, map: &RunMap) -> Result<Option<WindowRow>> {
        if !(step + 1).is_multiple_of(self.window_len) {
            return Ok(None);
        }
        Ok(Some(self.close_window(step + 1, map.window()?)))
    }

    /// Closes the window in progress, if it holds any step (the end of a run).
    pub(crate) fn flush_partial_window(&mut self, map: &RunMap) -> Result<Option<WindowRow>> {
        if self.window.summary().steps == 0 {
            return Ok(None);
        }
        Ok(Some(self.close_window(self.total.summary().steps, map.window()?)))
    }

    fn close_window(&mut self, end_step: u64, map: Option<MapWindow>) -> WindowRow {
        let figures = self.window.summary();
        self.window.clear();
        let row = WindowRow {
            window: self.windows.len() as u64,
            end_step,
            cumulative_distance_m: self.total.summary().distance_m,
            figures,
            map,
        };
        self.windows.push(row);
        row
    }

    /// Steps counted so far.
    pub(crate) fn steps(&self) -> u64 {
        self.total.summary().steps
    }

    /// The progress report after `step` steps, `row` being the latest window.
    pub(crate) fn progress(&self, step: u64, row: &WindowRow) -> Progress {
        Progress {
            step,
            total: self.planned,
            failures: self.total.summary().failures,
            window_m_per_failure: row.figures.mean_distance_between_failures_m,
            live_url: None,
        }
    }

    /// The run's outcome: the trajectory tail is the part spent in the last world.
    pub(crate) fn finish<L>(
        self,
        agent: L,
        wall_time_s: f64,
        interrupted: bool,
        record_stats: Option<RecordStats>,
    ) -> RunOutcome<L> {
        let tail = self.tail.summary();
        let last = self.current;
        let in_last = || self.trajectory.iter().filter(move |(_, _, w)| *w == last);
        RunOutcome {
            agent,
            total: self.total.summary(),
            last_window: (tail.steps > 0).then_some(tail),
            per_world: self.per_world.iter().map(RunMetrics::summary).collect(),
            last_world: last,
            windows: self.windows,
            trajectory: in_last().map(|(p, _, _)| *p).collect(),
            failure_points: in_last().filter(|(_, f, _)| *f).map(|(p, _, _)| *p).collect(),
            wall_time_s,
            interrupted,
            record_stats,
            // The loop adds its map and goal figures, which the tally does not keep.
            map: None,
            goal: None,
            robots: None,
            robot_agents: Vec::new(),
        }
    }
}
