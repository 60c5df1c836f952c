//! Python keywords → the one configuration schema.
//!
//! `sonarq.train`, `Env`, `VecEnv`, `Agent` and `config` all take `config=` (a TOML file's path,
//! or a dict shaped like the file) and keywords named like the file's keys (`steps=`,
//! `env={"sonar": {"rays": 3}}`, `agent={"n_clusters": 20}`). Both become layers of the facade's
//! `ConfigLayers`, deserialised once by the same serde schema as the TOML file and the CLI, so
//! the same key means the same thing everywhere. The flat keywords of earlier versions
//! (`dropout=`, `n_clusters=` on `train`, ...) still work through [`DEPRECATED_KEYWORDS`] and warn.

use std::path::PathBuf;

use pyo3::exceptions::PyDeprecationWarning;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use serde_json::Value;
use sonarq::config::{live_keys, parse_record_every};
use sonarq::{ConfigLayers, RunConfig, ValidConfig};

use crate::error::{BindError, BindResult, from_facade};

/// Flat keywords of earlier versions and the config key each stands for (deprecated: they warn).
pub const DEPRECATED_KEYWORDS: [(&str, &str); 34] = [
    ("robot", "env.robot.preset"),
    ("sonar_rays", "env.sonar.rays"),
    ("beam_width_deg", "env.sonar.beam_width_deg"),
    ("max_range", "env.sonar.max_range_m"),
    ("reduction", "env.sonar.reduction"),
    ("noise_std", "env.sonar.range_noise_const_m"),
    ("noise_proportional", "env.sonar.range_noise_proportional"),
    ("angle_noise_deg", "env.sonar.angle_noise_deg"),
    ("dropout", "env.sonar.dropout_prob"),
    ("danger_zone", "env.danger_zone_m"),
    ("safe_margin", "env.safe_margin_m"),
    ("front_clearance", "env.front_clearance_m"),
    ("max_recovery_moves", "env.max_recovery_moves"),
    ("recovery_back_off", "env.recovery_back_off_m"),
    ("recovery_turn_deg", "env.recovery_turn_deg"),
    ("n_clusters", "agent.n_clusters"),
    ("clusters", "agent.n_clusters"),
    ("eta", "agent.eta"),
    ("alpha", "agent.alpha"),
    ("gamma", "agent.gamma"),
    ("lam", "agent.lam"),
    ("epsilon", "agent.epsilon"),
    ("temperature", "agent.temperature"),
    ("watkins_cut", "agent.watkins_cut"),
    ("bootstrap_on_failure", "agent.bootstrap_on_failure"),
    ("policy", "agent.policy"),
    ("bins", "grid.bins"),
    ("max_clusters", "grow.max_clusters"),
    ("threshold", "grow.threshold"),
    ("tilings", "linear.tilings"),
    ("tiles", "linear.tiles"),
    ("pairs", "linear.pairs"),
    ("traces", "linear.traces"),
    ("record", "record.every"),
];

/// How a call's keywords map onto the schema.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Keywords {
    /// Top-level keys of the config file (`steps`, `seed`, `env`, `agent`, ...).
    Run,
    /// `Agent(...)`: the `[agent]` table's keys (`n_clusters`, `eta`, ...), plus the top-level
    /// `learner`, `seed`, `agent`, `grid`, `linear` and `grow`.
    Agent,
}

/// The top-level keys `Agent(...)` takes as themselves rather than as `[agent]` keys.
const AGENT_TOP_LEVEL: [&str; 6] = ["learner", "seed", "agent", "grid", "linear", "grow"];

/// The keyword of the `[robots]` table, which also takes a count alone (`robots=3`).
const ROBOTS_KEYWORD: &str = "robots";

/// The keyword naming a preset: its layer goes under `config=` and the other keywords.
const PRESET_KEYWORD: &str = "preset";

/// The layers of `preset=`, `config=` and the other keywords, in that order (later ones win).
pub fn layers(
    py: Python<'_>,
    config: Option<&Bound<'_, PyAny>>,
    keywords: Option<&Bound<'_, PyDict>>,
    shape: Keywords,
) -> BindResult<ConfigLayers> {
    let mut layers = ConfigLayers::new();
    let preset =
        keywords.map(|k| k.get_item(PRESET_KEYWORD)).transpose().map_err(BindError::Python)?.flatten();
    if let Some(preset) = preset.filter(|p| !p.is_none()) {
        let name: String = preset
            .extract()
            .map_err(|_| BindError::Type("`preset` must be a preset's name, e.g. \"wander\"".into()))?;
        layers.add_preset(&name).map_err(from_facade)?;
    }
    if let Some(config) = config.filter(|c| !c.is_none()) {
        if let Ok(dict) = config.cast::<PyDict>() {
            layers.add_tree(to_value(dict.as_any(), "config")?, "config").map_err(from_facade)?;
        } else if config.is_instance_of::<PyString>() || config.extract::<PathBuf>().is_ok() {
            let path: PathBuf = config.extract().map_err(|_| type_error("config"))?;
            layers.add_file(&path).map_err(from_facade)?;
        } else {
            return Err(type_error("config"));
        }
    }
    for (key, value) in keywords.into_iter().flat_map(pyo3::types::PyDictMethods::iter) {
        let key: String = key.extract().map_err(|_| BindError::Type("keywords must be strings".into()))?;
        if key == PRESET_KEYWORD {
            continue;
        }
        let origin = format!("keyword `{key}`");
        let mut value = to_value(&value, &key)?;
        if shape == Keywords::Run && key == ROBOTS_KEYWORD && !value.is_object() {
            // `robots=K` is short for `robots={"count": K}`.
            layers.set("robots.count", value, &origin).map_err(from_facade)?;
            continue;
        }
        if shape == Keywords::Run && key == LIVE_KEYWORD && !value.is_object() {
            for (dotted, v) in live_shorthand(&value)? {
                layers.set(dotted, v, &origin).map_err(from_facade)?;
            }
            continue;
        }
        let dotted = match shape {
            Keywords::Agent if !AGENT_TOP_LEVEL.contains(&key.as_str()) => format!("agent.{key}"),
            // `record` is both a table (`record={"every": 1}`) and an old flat keyword.
            _ if value.is_object() => key.clone(),
            _ => match DEPRECATED_KEYWORDS.iter().find(|(old, _)| *old == key) {
                Some((old, new)) => {
                    warn_deprecated(py, old, new)?;
                    if let (&"record", Value::String(s)) = (old, &value) {
                        value = parse_record_every(s).map(Value::from).ok_or_else(|| {
                            BindError::Value(format!("`record` must be off, every or a number, got {s:?}"))
                        })?;
                    }
                    (*new).to_owned()
                }
                None => key.clone(),
            },
        };
        layers.set(&dotted, value, &origin).map_err(from_facade)?;
    }
    Ok(layers)
}

/// The keyword of the live view, as `train --live [HOST:PORT]`: `True`, `False`, `"HOST:PORT"`,
/// or the `[live]` table as a dict (`{"enabled": True, "rate": "max"}`).
const LIVE_KEYWORD: &str = "live";

/// The keys of `live=True` (`live.enabled`), `live=False` and `live="HOST:PORT"` (also
/// `live.address`, `live.port`; a bare `"PORT"` or `"HOST"` sets one of them). A dict is not
/// short: it is the `[live]` table, as in a config file.
fn live_shorthand(value: &Value) -> BindResult<Vec<(&'static str, Value)>> {
    match value {
        Value::Bool(on) => Ok(vec![("live.enabled", Value::Bool(*on))]),
        Value::String(text) => live_keys(text).map_err(from_facade),
        _ => Err(BindError::Type(
            "`live` must be True, False, \"HOST:PORT\" or a dict of [live] keys (enabled, address, port, rate)".into(),
        )),
    }
}

/// The layers built into one validated configuration.
pub fn valid_config(
    py: Python<'_>,
    config: Option<&Bound<'_, PyAny>>,
    keywords: Option<&Bound<'_, PyDict>>,
    shape: Keywords,
) -> BindResult<ValidConfig> {
    let config: RunConfig = layers(py, config, keywords, shape)?.build().map_err(from_facade)?;
    config.validate().map_err(from_facade)
}

/// The run configuration with keywords as the keys of one table: `table_config("map", {"resolution_m": 0.1})`
/// sets `map.resolution_m` over the defaults, through the one schema (errors name the dotted key
/// and the keyword).
pub fn table_config(table: &str, keywords: Option<&Bound<'_, PyDict>>) -> BindResult<RunConfig> {
    let mut layers = ConfigLayers::new();
    for (key, value) in keywords.into_iter().flat_map(pyo3::types::PyDictMethods::iter) {
        let key: String = key.extract().map_err(|_| BindError::Type("keywords must be strings".into()))?;
        let dotted = format!("{table}.{key}");
        layers.set(&dotted, to_value(&value, &dotted)?, &format!("keyword `{key}`")).map_err(from_facade)?;
    }
    Ok(layers.build().map_err(from_facade)?.validate().map_err(from_facade)?.into_inner())
}

/// A Python value as the layers' JSON-like tree; integers beyond 64 bits and values with no
/// config meaning (None, objects) are errors naming the key.
pub fn to_value(value: &Bound<'_, PyAny>, key: &str) -> BindResult<Value> {
    check_integers(value, key)?;
    pythonize::depythonize::<Value>(value)
        .map_err(|e| BindError::Type(format!("`{key}` has a value with no config meaning ({e})")))
}

/// Fails on the first integer (in nested dicts and lists too) beyond 64 bits, naming its key.
fn check_integers(value: &Bound<'_, PyAny>, key: &str) -> BindResult<()> {
    if value.is_instance_of::<pyo3::types::PyInt>() {
        if value.extract::<i64>().is_err() && value.extract::<u64>().is_err() {
            return Err(BindError::Value(format!(
                "`{key}` = {value}: out of range (a config integer is at most 2**64 - 1)"
            )));
        }
    } else if let Ok(dict) = value.cast::<PyDict>() {
        for (k, v) in dict.iter() {
            check_integers(&v, &format!("{key}.{k}"))?;
        }
    } else if let Ok(list) = value.cast::<pyo3::types::PyList>() {
        for (i, v) in list.iter().enumerate() {
            check_integers(&v, &format!("{key}[{i}]"))?;
        }
    }
    Ok(())
}

fn type_error(key: &str) -> BindError {
    BindError::Type(format!("`{key}` must be a TOML file's path or a dict of config keys"))
}

fn warn_deprecated(py: Python<'_>, old: &str, new: &str) -> BindResult<()> {
    let message = format!(
        "the keyword `{old}` is deprecated: it is the config key `{new}`; pass {} (or put it in config=)",
        keyword_form(new)
    );
    let category = py.get_type::<PyDeprecationWarning>();
    let message = std::ffi::CString::new(message).map_err(|e| BindError::Value(e.to_string()))?;
    PyErr::warn(py, &category, &message, 2).map_err(BindError::Python)
}

/// The keyword form of a dotted key: `env.sonar.rays` → `env={'sonar': {'rays': ...}}`.
fn keyword_form(dotted: &str) -> String {
    let mut parts = dotted.split('.');
    let first = parts.next().unwrap_or(dotted);
    let rest: Vec<&str> = parts.collect();
    let inner = rest.iter().rev().fold("...".to_owned(), |inner, part| format!("{{'{part}': {inner}}}"));
    format!("{first}={inner}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deprecated_keywords_name_real_keys_and_read_as_keywords() {
        let defaults = serde_json::to_value(RunConfig::default()).expect("serialises");
        for (old, new) in DEPRECATED_KEYWORDS {
            let key = new.strip_suffix(".preset").unwrap_or(new);
            assert!(key.split('.').try_fold(&defaults, |v, p| v.get(p)).is_some(), "{old} → {new}");
        }
        assert_eq!(keyword_form("env.sonar.rays"), "env={'sonar': {'rays': ...}}");
        assert_eq!(keyword_form("agent.eta"), "agent={'eta': ...}");
    }
}
