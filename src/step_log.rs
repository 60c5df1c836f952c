//! What a run logs as it goes: `run.mcap` (the recorder) and the live view (the same topics over
//! the Foxglove WebSocket protocol), fed from the loop, with the buffers a recorded or shown step
//! needs. With several worlds only the first is logged (its scene is the file's and the view's).
//!
//! The two are independent message builders: the file keeps `record.every`'s steps, the view
//! the steps its throttle picks while a viewer is connected. Neither reads anything the loop
//! computes with, so neither changes the run's numbers.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use sonarq_learn::Decision;
use sonarq_record::live::{LiveConfig, LiveView};
use sonarq_record::{Event, EventKind, GoalMarker, MapGrid, RecordConfig, RecordStats, Recorder, StepRecord};
use sonarq_sim::goal::{FinishedGoal, GoalEnd};
use sonarq_sim::{Env, RecoveryOutcome, StepOutcome};

use crate::error::Result;
use crate::mapping::RunMap;
use crate::outcome::WindowRow;
use crate::scene::scene_info;

/// The run's log, if recording is on, and its live view, if served.
pub(crate) struct StepLog {
    recorder: Option<Recorder>,
    live: Option<LiveView>,
    /// Whether the step in progress is logged (its world is the first).
    logging: bool,
    /// Whether the step in progress carries its sonar rays into the file (a recorded step).
    recorded: bool,
    /// Whether the live view publishes the step in progress.
    shown: bool,
    sensed: Vec<f64>,
    /// The goal last logged on `/goal` (goal task only).
    last_goal: Option<[f64; 2]>,
}

impl StepLog {
    /// The log of a run whose first world `env` is in: the live view if `live.enabled` (started
    /// first, so that a taken port fails before any file is written), and the file unless
    /// `mcap_path` is `None` or recording is off.
    pub(crate) fn open(
        mcap_path: Option<&Path>,
        record: &RecordConfig,
        live: &LiveConfig,
        env: &Env,
    ) -> Result<Self> {
        let scene = scene_info(env);
        let live = LiveView::start_if_enabled(live, record, &scene)?;
        let recorder = match mcap_path {
            Some(path) => Recorder::create_if_enabled(path, record, &scene)?,
            None => None,
        };
        Ok(Self {
            recorder,
            live,
            logging: false,
            recorded: false,
            shown: false,
            sensed: Vec::new(),
            last_goal: None,
        })
    }

    /// The live view's URL (`ws://127.0.0.1:8765`), if it is served.
    pub(crate) fn live_url(&self) -> Option<&str> {
        self.live.as_ref().map(LiveView::url)
    }

    /// Before policy step `step` in world `world`: whether the step is logged. Holds the loop to
    /// the live view's rate while its world is shown (returning early once `stop` is set), and
    /// keeps the readings the action is chosen from, for `/agent`.
    pub(crate) fn before_step(&mut self, step: u64, world: usize, env: &Env, stop: &AtomicBool) -> bool {
        self.logging = world == 0 && (self.recorder.is_some() || self.live.is_some());
        self.recorded = self.logging && self.recorder.as_ref().is_some_and(|r| r.config().records(step));
        self.shown = false;
        if let Some(live) = self.live.as_mut().filter(|_| world == 0) {
            live.pace(step, stop);
            self.shown = live.wants(step);
        }
        self.sensed.clear();
        if self.recorded || self.shown {
            self.sensed.extend_from_slice(env.readings());
        }
        self.logging
    }

    /// After a logged step: its pose, rays (recorded steps only), decision and reward; `x` is
    /// the coded input the decision was made from.
    pub(crate) fn after_step(
        &mut self,
        step: u64,
        env: &Env,
        d: &Decision,
        q_row: &[f64],
        outcome: &StepOutcome,
        x: &[f64],
    ) -> Result<()> {
        // Every step feeds `/robot/path`; only recorded or shown steps carry the rays, exactly
        // as the sonars sensed them (noise and dropouts included: no second, noiseless cast).
        // Each of the two reads the rays only of the steps it takes.
        let captured = self.recorded || self.shown;
        let pose = env.pose();
        let movers = if captured { env.mover_positions() } else { Vec::new() };
        let rec = StepRecord {
            step,
            pose: [pose.x, pose.y, pose.theta],
            ray_ranges: if captured { env.sensed_rays() } else { &[] },
            readings_m: &self.sensed,
            x: if captured { x } else { &[] },
            cluster: d.cluster,
            action: d.action,
            td_error: d.td_error,
            q_row,
            reward: outcome.reward,
            movers: &movers,
        };
        if let Some(file) = self.recorder.as_mut() {
            file.record_step(&rec)?;
        }
        if let Some(live) = self.live.as_mut() {
            live.step(&rec, self.shown)?;
        }
        Ok(())
    }

    /// Where the other robots of a run of several are after logged step `step` (robot `k + 1`
    /// at `poses[k]`): frames `robot_<k+1>` in the file (the live view is not served for
    /// several robots).
    pub(crate) fn robots(&mut self, step: u64, poses: &[[f64; 3]]) -> Result<()> {
        match self.recorder.as_mut() {
            Some(file) => Ok(file.record_robots(step, poses)?),
            None => Ok(()),
        }
    }

    /// The goal task's news in world `world` at `step` (the first world only): the goal that
    /// ended, if one did, as an event on `/events`, and `goal` on `/goal` when it moved.
    pub(crate) fn goal(
        &mut self,
        step: u64,
        world: usize,
        ended: Option<&FinishedGoal>,
        goal: &GoalMarker,
    ) -> Result<()> {
        if world != 0 || (self.recorder.is_none() && self.live.is_none()) {
            return Ok(());
        }
        if let Some(event) = ended.map(|e| goal_event(step, e)) {
            if let Some(file) = self.recorder.as_mut() {
                file.record_event(&event)?;
            }
            if let Some(live) = self.live.as_mut() {
                live.event(&event)?;
            }
        }
        if self.last_goal != Some(goal.position_m) {
            self.last_goal = Some(goal.position_m);
            if let Some(file) = self.recorder.as_mut() {
                file.record_goal(step, goal)?;
            }
            if let Some(live) = self.live.as_mut() {
                live.goal(step, goal)?;
            }
        }
        Ok(())
    }

    /// After the recovery that followed a logged failure.
    pub(crate) fn after_recovery(
        &mut self,
        step: u64,
        env: &Env,
        outcome: &StepOutcome,
        recovery: &RecoveryOutcome,
    ) -> Result<()> {
        // The simulator reports only where the recovery left the robot.
        let p = env.pose();
        let poses = [[p.x, p.y, p.theta]];
        let events = failure_events(step, outcome, recovery);
        if let Some(file) = self.recorder.as_mut() {
            file.record_recovery(step, &poses)?;
            for event in &events {
                file.record_event(event)?;
            }
        }
        if let Some(live) = self.live.as_mut() {
            // Published if the failing step was; the view's path takes the pose either way.
            live.recovery(step, &poses)?;
            for event in &events {
                live.event(event)?;
            }
        }
        Ok(())
    }

    /// A finished learning-curve window.
    pub(crate) fn window(&mut self, row: &WindowRow) -> Result<()> {
        let last_step = row.end_step.saturating_sub(1);
        if let Some(file) = self.recorder.as_mut() {
            file.record_metrics(last_step, row)?;
        }
        if let Some(live) = self.live.as_mut() {
            live.metrics(last_step, row)?;
        }
        Ok(())
    }

    /// The occupancy map of `run_map` at a window's end (its last step `last_step`), on `/map`,
    /// if the run maps and anything logs.
    pub(crate) fn map(&mut self, last_step: u64, run_map: &RunMap) -> Result<()> {
        if self.recorder.is_none() && self.live.is_none() {
            return Ok(());
        }
        let Some((grid, occupancy)) = run_map.occupancy() else { return Ok(()) };
        let map = MapGrid {
            origin_m: grid.origin(),
            resolution_m: grid.resolution_m(),
            width: grid.width(),
            height: grid.height(),
            occupancy: &occupancy,
        };
        if let Some(file) = self.recorder.as_mut() {
            file.record_map(last_step, &map)?;
        }
        if let Some(live) = self.live.as_mut() {
            live.map(last_step, &map)?;
        }
        Ok(())
    }

    /// Finishes the file and stops the live view (both, whichever fails); what the file holds.
    pub(crate) fn finish(self) -> Result<Option<RecordStats>> {
        let stats = self.recorder.map(Recorder::finish).transpose();
        let stopped = self.live.map(LiveView::finish).transpose();
        let stats = stats?;
        stopped?;
        Ok(stats)
    }
}

/// The recorder's events for one failure and the recovery after it (the recorder writes the
/// step and what each kind means).
/// The `/events` entry of a goal that ended at `step`.
fn goal_event(step: u64, ended: &FinishedGoal) -> Event {
    let steps = u32::try_from(ended.steps).unwrap_or(u32::MAX);
    let kind = match ended.end {
        GoalEnd::Reached => EventKind::GoalReached { steps },
        GoalEnd::TimedOut => EventKind::GoalTimedOut { steps },
        GoalEnd::Abandoned => EventKind::GoalAbandoned { steps },
    };
    let [x, y] = ended.position;
    let detail =
        format!("goal at ({x:.2}, {y:.2}), {:.2} m driven, {} failures", ended.driven_m, ended.failures);
    Event { step, kind, detail }
}

fn failure_events(step: u64, outcome: &StepOutcome, recovery: &RecoveryOutcome) -> [Event; 2] {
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
        Event { step, kind: after, detail: escape_detail(recovery) },
    ]
}

/// What the failure-loop escape did in `recovery`, for the recovery event's detail (empty when
/// it did nothing).
fn escape_detail(recovery: &RecoveryOutcome) -> String {
    let failures = match recovery.escape_failures {
        0 => String::new(),
        1 => ", 1 failure".to_owned(),
        n => format!(", {n} failures"),
    };
    if recovery.escape_reset {
        "failure loop: escape reset to a random free pose".to_owned()
    } else if recovery.escaped {
        format!("failure loop: escape manoeuvre of {} moves{failures}", recovery.escape_moves)
    } else {
        String::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_recovery_event_tells_what_the_escape_did() {
        let failed = StepOutcome { reward: -1.0, failure: true, bumped: true, ..StepOutcome::default() };
        let plain = RecoveryOutcome { moves: 2, ..RecoveryOutcome::default() };
        assert_eq!(failure_events(5, &failed, &plain)[1].detail, "", "no escape, no detail");
        let escaped = RecoveryOutcome {
            moves: 3,
            escaped: true,
            escape_moves: 19,
            escape_failures: 1,
            ..RecoveryOutcome::default()
        };
        let [failure, recovery] = failure_events(5, &failed, &escaped);
        assert_eq!(failure.kind, EventKind::Failure { bumped: true, danger: false });
        assert_eq!(recovery.kind, EventKind::Recovery { moves: 3 });
        assert_eq!(recovery.detail, "failure loop: escape manoeuvre of 19 moves, 1 failure");
        let reset = RecoveryOutcome { escape_reset: true, ..RecoveryOutcome::default() };
        assert_eq!(
            failure_events(5, &failed, &reset)[1].detail,
            "failure loop: escape reset to a random free pose"
        );
    }
}
