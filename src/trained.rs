//! What an agent was trained with, kept with it: the context its checkpoint carries (the task
//! and `[goal]`, the input coding, the action set and the failure-loop escape), and an
//! evaluation adopting it (`eval --agent A` needs neither the training's preset nor its config).

use std::path::Path;

use serde_json::Value;
use sonarq_learn::checkpoint;

use crate::config::{ConfigLayers, RunConfig, TRAINED_KEYS, value_at};
use crate::error::Result;
use crate::outputs::files;

/// Adds to `layers`, wherever no layer set it, every leaf of what the agent at `agent_path` was
/// trained with: its checkpoint's context ([`RunConfig::training_context`]) or, for a checkpoint without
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
        (RunConfig::from_file(&config_path)?.training_context()?, origin)
    };
    let mut leaves = Vec::new();
    for key in TRAINED_KEYS {
        if let Some(value) = value_at(&context, key) {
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
