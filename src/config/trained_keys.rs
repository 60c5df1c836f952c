//! The keys of a run configuration that say what an agent was trained with, and their values as
//! the context a checkpoint carries (the `trained` module adopts them for an evaluation).

use serde_json::{Map, Value};

use super::RunConfig;
use crate::error::{Error, Result};

/// What an evaluation takes from the agent's training run unless a layer sets it: the task and
/// its `[goal]`, and what the agent's states and actions mean — the input coding, the action set
/// and the failure-loop escape (so `eval --agent` of a `--preset wander` or `--preset goal` run
/// needs no preset).
pub const TRAINED_KEYS: [&str; 5] = ["task", "goal", "coding", "env.actions", "env.escape"];

impl RunConfig {
    /// The context a training run writes into its checkpoint: its [`TRAINED_KEYS`], as one
    /// nested object (`{"task": .., "goal": {..}, "env": {"actions": [..], "escape": {..}}, ..}`).
    pub fn training_context(&self) -> Result<Value> {
        let tree = serde_json::to_value(self).map_err(|e| Error::invalid("config", "", e.to_string()))?;
        let mut out = Value::Object(Map::new());
        for key in TRAINED_KEYS {
            if let Some(value) = value_at(&tree, key) {
                insert(&mut out, key, value.clone());
            }
        }
        Ok(out)
    }
}

/// The value at dotted `key` of `tree`, if any.
pub fn value_at<'a>(tree: &'a Value, key: &str) -> Option<&'a Value> {
    key.split('.').try_fold(tree, |v, part| v.get(part))
}

/// Sets `value` at dotted `key` of the object `tree`, making the tables on the way.
fn insert(tree: &mut Value, key: &str, value: Value) {
    let mut node = tree;
    let mut parts = key.split('.').peekable();
    while let Some(part) = parts.next() {
        let Value::Object(map) = node else { return };
        if parts.peek().is_none() {
            map.insert(part.to_owned(), value);
            return;
        }
        node = map.entry(part.to_owned()).or_insert_with(|| Value::Object(Map::new()));
    }
}
