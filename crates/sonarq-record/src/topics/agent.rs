//! `/agent`: one `sonarq.AgentStep` per recorded step, JSON with a JSON Schema of its own.
//!
//! sonarq's own messages stay JSON: Foxglove's Raw Messages and Plot panels read them as they
//! are, the schema documents every field, and there is no generated protobuf descriptor to keep
//! in step with the struct.

use serde::Serialize;
use serde_json::{Value, json};

use crate::input::StepRecord;
use crate::topics::geometry::quantize;
use crate::topics::json::{JsonTime, time_schema};

/// Schema name of `/agent`.
pub const AGENT_STEP: &str = "sonarq.AgentStep";

/// Readings on `/agent` are stored to 0.1 mm (a short decimal in JSON).
const READING_STEPS_PER_M: f64 = 1e4;

/// `sonarq.AgentStep` as serialised.
#[derive(Debug, Serialize)]
pub(crate) struct AgentStep<'a> {
    timestamp: JsonTime,
    step: u64,
    cluster: usize,
    action: usize,
    td_error: Option<f64>,
    q_row: &'a [f64],
    reward: f64,
    readings_m: &'a [f64],
    x: &'a [f64],
}

impl<'a> AgentStep<'a> {
    /// The message for `rec` at log time `t`; `readings` is scratch space for the stored
    /// readings.
    pub(crate) fn new(rec: &StepRecord<'a>, t: u64, readings: &'a mut Vec<f64>) -> Self {
        readings.clear();
        readings.extend(rec.readings_m.iter().map(|&r| quantize(r, READING_STEPS_PER_M)));
        Self {
            timestamp: JsonTime::from_ns(t),
            step: rec.step,
            cluster: rec.cluster,
            action: rec.action,
            td_error: rec.td_error,
            q_row: rec.q_row,
            reward: rec.reward,
            readings_m: readings,
            x: rec.x,
        }
    }
}

fn count(description: &str) -> Value {
    json!({ "type": "integer", "minimum": 0, "description": description })
}

fn nullable_number(description: &str) -> Value {
    json!({ "type": ["number", "null"], "description": description })
}

fn numbers(description: &str) -> Value {
    json!({ "type": "array", "items": { "type": ["number", "null"] }, "description": description })
}

/// The JSON Schema of `sonarq.AgentStep`.
pub fn agent_step_schema() -> Value {
    json!({
        "title": AGENT_STEP,
        "description": "One policy step of the sonarq agent: what it sensed and coded, its Kohonen \
                        winner, action, TD error and Q row",
        "type": "object",
        "properties": {
            "timestamp": time_schema("Simulated time of the step"),
            "step": count("Policy step index"),
            "cluster": count("Winning Kohonen cluster k"),
            "action": count("Action taken (0 forward, 1 left, 2 right with the default action set)"),
            "td_error": nullable_number("TD error of the update this step made; null when no update \
                                         was made (first step of a trial)"),
            "q_row": numbers("Q[k, ·] after the step, one value per action (null only for a \
                              non-finite value)"),
            "reward": nullable_number("Reward of the step (−1 on failure, 0 otherwise)"),
            "readings_m": numbers("The raw readings the agent coded for this step's action, \
                                   metres, stored to 0.1 mm (sensed at the pose before the step; \
                                   null for a non-finite reading)"),
            "x": numbers("The coded input vector the agent acted on, exactly (null only for a \
                          non-finite value)")
        },
        "required": ["timestamp", "step", "cluster", "action", "td_error", "q_row", "reward",
                     "readings_m", "x"]
    })
}
