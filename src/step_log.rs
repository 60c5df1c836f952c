//! What a run logs to `run.mcap` as it goes: the recorder, fed from the loop, with the buffers a
//! recorded step needs. With several worlds only the first is logged (its scene is the file's).

use std::path::Path;

use sonarq_learn::Decision;
use sonarq_record::{Event, EventKind, RecordConfig, RecordStats, Recorder, StepRecord};
use sonarq_sim::{Env, RecoveryOutcome, StepOutcome};

use crate::error::Result;
use crate::outcome::WindowRow;
use crate::scene::scene_info;

/// The run's log, if recording is on.
pub(crate) struct StepLog {
    recorder: Option<Recorder>,
    /// Whether the step in progress is logged (its world is the first).
    logging: bool,
    /// Whether the step in progress carries its sonar rays (a recorded step).
    recorded: bool,
    sensed: Vec<f64>,
}

impl StepLog {
    /// The log of a run whose first world `env` is in; nothing when `mcap_path` is `None` or
    /// recording is off.
    pub(crate) fn open(mcap_path: Option<&Path>, config: &RecordConfig, env: &Env) -> Result<Self> {
        let recorder = match mcap_path {
            Some(path) => Recorder::create_if_enabled(path, config, &scene_info(env))?,
            None => None,
        };
        Ok(Self { recorder, logging: false, recorded: false, sensed: Vec::new() })
    }

    /// Before policy step `step` in world `world`: whether the step is logged. Keeps the
    /// readings the action is chosen from, for `/agent`.
    pub(crate) fn before_step(&mut self, step: u64, world: usize, env: &Env) -> bool {
        self.logging = world == 0 && self.recorder.is_some();
        self.recorded = self.logging && self.recorder.as_ref().is_some_and(|r| r.config().records(step));
        self.sensed.clear();
        if self.recorded {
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
        let Some(rec) = self.recorder.as_mut() else { return Ok(()) };
        // Every step feeds `/robot/path`; only recorded steps carry the rays, exactly as the
        // sonars sensed them (noise and dropouts included: no second, noiseless cast).
        let pose = env.pose();
        rec.record_step(&StepRecord {
            step,
            pose: [pose.x, pose.y, pose.theta],
            ray_ranges: if self.recorded { env.sensed_rays() } else { &[] },
            readings_m: &self.sensed,
            x: if self.recorded { x } else { &[] },
            cluster: d.cluster,
            action: d.action,
            td_error: d.td_error,
            q_row,
            reward: outcome.reward,
        })?;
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
        let Some(rec) = self.recorder.as_mut() else { return Ok(()) };
        // The simulator reports only where the recovery left the robot.
        let p = env.pose();
        rec.record_recovery(step, &[[p.x, p.y, p.theta]])?;
        for event in failure_events(step, outcome, recovery) {
            rec.record_event(&event)?;
        }
        Ok(())
    }

    /// A finished learning-curve window.
    pub(crate) fn window(&mut self, row: &WindowRow) -> Result<()> {
        if let Some(rec) = self.recorder.as_mut() {
            rec.record_metrics(row.end_step.saturating_sub(1), row)?;
        }
        Ok(())
    }

    /// Finishes the file; what it holds.
    pub(crate) fn finish(self) -> Result<Option<RecordStats>> {
        Ok(self.recorder.map(Recorder::finish).transpose()?)
    }
}

/// The recorder's events for one failure and the recovery after it (the recorder writes the
/// step and what each kind means).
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
        let failed =
            StepOutcome { reward: -1.0, failure: true, bumped: true, danger: false, distance_m: 0.0 };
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
