//! What an agent was trained with, kept with it: the context its checkpoint carries (the task
//! and `[goal]`, the input coding, the action set and the failure-loop escape), and an
//! evaluation adopting it (`eval --agent A` needs neither the training's preset nor its config).

use std::path::Path;

use serde_json::{Map, Value};
use sonarq_learn::checkpoint;

use crate::config::{ConfigLayers, RunConfig};
use crate::error::{Error, Result};
use crate::outputs::files;

/// What an evaluation takes from the agent's training run unless a layer sets it: the task and
/// its `[goal]`, and what the agent's states and actions mean — the input coding, the action set
/// and the failure-loop escape (so `eval --agent` of a `--preset wander` or `--preset goal` run
/// needs no preset).
pub const TRAINED_KEYS: [&str; 5] = ["task", "goal", "coding", "env.actions", "env.escape"];

/// The context a training run writes into its checkpoint: the [`TRAINED_KEYS`] of `config`, as
/// one nested object (`{"task": .., "goal": {..}, "env": {"actions": [..], "escape": {..}}, ..}`).
pub fn training_context(config: &RunConfig) -> Result<Value> {
    let tree = serde_json::to_value(config).map_err(|e| Error::invalid("config", "", e.to_string()))?;
    let mut out = Value::Object(Map::new());
    for key in TRAINED_KEYS {
        if let Some(value) = at(&tree, key) {
            insert(&mut out, key, value.clone());
        }
    }
    Ok(out)
}

/// Adds to `layers`, wherever no layer set it, every leaf of what the agent at `agent_path` was
/// trained with: its checkpoint's context ([`training_context`]) or, for a checkpoint without
/// one, the [`TRAINED_KEYS`] of the training run's `config.toml` beside it. Whether either was
/// found (a bare checkpoint from elsewhere has neither).
pub fn adopt_training_run(layers: &mut ConfigLayers, agent_path: &Path) -> Result<bool> {
    // A missing or non-regular checkpoint has no context; loading it reports the problem.
    let context = if agent_path.is_file() { checkpoint::read_context(agent_path)? } else { None };
    let (context, origin) = if let Some(context) = context {
        (context, format!("{} (what the agent was trained with)", agent_path.display()))
    } else {
        let Some(config_path) = agent_path.parent().map(|d| d.join(files::CONFIG)) else {
            return Ok(false);
        };
        if !config_path.is_file() {
            return Ok(false);
        }
        let origin = format!("{} (the agent's training run)", config_path.display());
        (training_context(&RunConfig::from_file(&config_path)?)?, origin)
    };
    let mut leaves = Vec::new();
    for key in TRAINED_KEYS {
        if let Some(value) = at(&context, key) {
            flatten(key, value.clone(), &mut leaves);
        }
    }
    for (key, value) in leaves {
        if !layers.is_set(&key) {
            layers.set(&key, value, &origin)?;
        }
    }
    Ok(true)
}

/// The value at dotted `key` of `tree`, if any.
fn at<'a>(tree: &'a Value, key: &str) -> Option<&'a Value> {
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

/// The leaves of `value` under the dotted `prefix`.
fn flatten(prefix: &str, value: Value, out: &mut Vec<(String, Value)>) {
    match value {
        Value::Object(map) => {
            for (k, v) in map {
                flatten(&format!("{prefix}.{k}"), v, out);
            }
        }
        leaf => out.push((prefix.to_owned(), leaf)),
    }
}
