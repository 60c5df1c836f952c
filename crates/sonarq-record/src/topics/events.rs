//! `/events`: failures, recoveries, external resets and the goal task's ends as `foxglove.Log`
//! messages.

use foxglove::messages::Log;
use foxglove::messages::log::Level;

use crate::input::{Event, EventKind};
use crate::topics::geometry::timestamp;

/// The `foxglove.Log` of `event` at log time `t`. Its text says each thing once:
/// `step <n>: <kind>` and `; <detail>` when the event has one.
pub(crate) fn event_log(event: &Event, t: u64) -> Log {
    let (level, name, what) = match event.kind {
        EventKind::Failure { bumped, danger } => (
            Level::Warning,
            "failure",
            match (bumped, danger) {
                (true, true) => "failure: bumper and danger zone".to_owned(),
                (true, false) => "failure: bumper".to_owned(),
                (false, true) => "failure: danger zone".to_owned(),
                (false, false) => "failure".to_owned(),
            },
        ),
        EventKind::Recovery { moves } => {
            (Level::Info, "recovery", format!("recovered after {}", moves_text(moves)))
        }
        EventKind::ExternalReset { moves } => (
            Level::Error,
            "external_reset",
            format!("recovery gave up after {}: placed at a random free pose", moves_text(moves)),
        ),
        EventKind::GoalReached { steps } => {
            (Level::Info, "goal_reached", format!("goal reached after {}", steps_text(steps)))
        }
        EventKind::GoalTimedOut { steps } => {
            (Level::Warning, "goal_timeout", format!("goal timed out after {}", steps_text(steps)))
        }
        EventKind::GoalAbandoned { steps } => {
            (Level::Info, "goal_abandoned", format!("goal abandoned after {}", steps_text(steps)))
        }
    };
    let mut message = format!("step {}: {what}", event.step);
    if !event.detail.is_empty() {
        message.push_str("; ");
        message.push_str(&event.detail);
    }
    Log {
        timestamp: Some(timestamp(t)),
        level: level as i32,
        message,
        name: name.to_owned(),
        file: String::new(),
        line: 0,
    }
}

fn moves_text(moves: u32) -> String {
    if moves == 1 { "1 move".to_owned() } else { format!("{moves} moves") }
}

fn steps_text(steps: u32) -> String {
    if steps == 1 { "1 step".to_owned() } else { format!("{steps} steps") }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn text(kind: EventKind, detail: &str) -> String {
        event_log(&Event { step: 140, kind, detail: detail.to_owned() }, 0).message
    }

    #[test]
    fn each_text_names_the_step_and_the_kind_once() {
        assert_eq!(text(EventKind::Failure { bumped: true, danger: false }, ""), "step 140: failure: bumper");
        assert_eq!(
            text(EventKind::Failure { bumped: true, danger: true }, ""),
            "step 140: failure: bumper and danger zone"
        );
        assert_eq!(text(EventKind::Recovery { moves: 1 }, ""), "step 140: recovered after 1 move");
        assert_eq!(
            text(EventKind::ExternalReset { moves: 40 }, "stuck"),
            "step 140: recovery gave up after 40 moves: placed at a random free pose; stuck"
        );
        assert_eq!(
            text(EventKind::GoalReached { steps: 87 }, "at (2.50, 1.00)"),
            "step 140: goal reached after 87 steps; at (2.50, 1.00)"
        );
        assert_eq!(text(EventKind::GoalTimedOut { steps: 1 }, ""), "step 140: goal timed out after 1 step");
        assert_eq!(text(EventKind::GoalAbandoned { steps: 5 }, ""), "step 140: goal abandoned after 5 steps");
    }

    #[test]
    fn levels_follow_the_kind() {
        let level = |kind| event_log(&Event { step: 0, kind, detail: String::new() }, 0).level;
        assert_eq!(level(EventKind::Failure { bumped: false, danger: true }), Level::Warning as i32);
        assert_eq!(level(EventKind::Recovery { moves: 2 }), Level::Info as i32);
        assert_eq!(level(EventKind::ExternalReset { moves: 2 }), Level::Error as i32);
        assert_eq!(level(EventKind::GoalReached { steps: 2 }), Level::Info as i32);
        assert_eq!(level(EventKind::GoalTimedOut { steps: 2 }), Level::Warning as i32);
    }
}
