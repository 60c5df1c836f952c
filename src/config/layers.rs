//! A configuration assembled from layers — a preset, a TOML file, CLI flags, Python keywords —
//! merged key by key (later layers win) and deserialised into [`RunConfig`] once.
//!
//! Every layer speaks the TOML file's nested keys. A layer is a JSON-like tree (TOML text, a
//! Python dict and a `KEY=VALUE` flag all become one), so the same key means the same thing from
//! every surface, and the one serde schema checks names, types and enum values. Errors name the
//! layer a bad key came from and its dotted path.

use std::path::Path;

use serde_json::{Map, Value};

use super::RunConfig;
use crate::error::{Error, KeyProblem, Result};

/// Largest config file read, bytes.
pub const MAX_CONFIG_BYTES: u64 = 4 * 1024 * 1024;

/// Layers of configuration, merged in the order they were added.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ConfigLayers {
    table: Map<String, Value>,
    /// `(dotted key, origin)` of every leaf set, in order (the last entry for a key wins).
    origins: Vec<(String, String)>,
}

impl ConfigLayers {
    /// No layer yet: building gives the defaults.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a layer of TOML text; `source` names it in errors. The text is first checked alone,
    /// so a bad key or value in it is reported with its line and column.
    pub fn add_toml(&mut self, text: &str, source: &str) -> Result<()> {
        let positioned = |e: toml::de::Error| {
            let (line, column) = e.span().map_or((0, 0), |span| line_column(text, span.start));
            Error::Config { file: source.to_owned(), line, column, message: e.message().to_owned() }
        };
        toml::from_str::<RunConfig>(text).map_err(positioned)?;
        let table: toml::Table = toml::from_str(text).map_err(positioned)?;
        let value = serde_json::to_value(table).map_err(|e| Error::Config {
            file: source.to_owned(),
            line: 0,
            column: 0,
            message: e.to_string(),
        })?;
        self.add_tree(value, source)
    }

    /// Adds a TOML config file as a layer (at most [`MAX_CONFIG_BYTES`]; a directory, device or
    /// FIFO is refused).
    pub fn add_file(&mut self, path: &Path) -> Result<()> {
        let text = sonarq_io::read_text_capped(path, MAX_CONFIG_BYTES)
            .map_err(|source| Error::Io { path: path.to_owned(), source })?;
        self.add_toml(&text, &path.display().to_string())
    }

    /// Adds a nested tree of keys (the TOML file's shape, e.g. `{"agent": {"n_clusters": 20}}`)
    /// set by `origin`.
    pub fn add_tree(&mut self, tree: Value, origin: &str) -> Result<()> {
        let Value::Object(map) = tree else {
            return Err(Error::Key {
                origin: origin.to_owned(),
                key: String::new(),
                problem: KeyProblem::Type,
                message: "expected a table of keys".into(),
            });
        };
        let mut leaves = Vec::new();
        merge(&mut self.table, map, "", &mut leaves);
        self.origins.extend(leaves.into_iter().map(|k| (k, origin.to_owned())));
        Ok(())
    }

    /// Sets the dotted `key` (`agent.n_clusters`) to `value`, from `origin`.
    pub fn set(&mut self, key: &str, value: Value, origin: &str) -> Result<()> {
        let mut tree = value;
        for part in key.rsplit('.') {
            if part.is_empty() {
                return Err(Error::Key {
                    origin: origin.to_owned(),
                    key: key.to_owned(),
                    problem: KeyProblem::Unknown,
                    message: "a key is dot-separated names, none empty".into(),
                });
            }
            let mut map = Map::new();
            map.insert(part.to_owned(), tree);
            tree = Value::Object(map);
        }
        self.add_tree(tree, origin)
    }

    /// Sets `KEY=VALUE` (what `--set` takes): VALUE is read as a TOML value (`20`, `0.5`, `true`,
    /// `"text"`, `[1, 2]`, `{ preset = "disc" }`); a bare word that is not one is a string.
    pub fn set_assignment(&mut self, assignment: &str, origin: &str) -> Result<()> {
        let Some((key, text)) = assignment.split_once('=') else {
            return Err(Error::Key {
                origin: origin.to_owned(),
                key: assignment.to_owned(),
                problem: KeyProblem::Value,
                message: "expected KEY=VALUE, e.g. agent.eta=0.02".into(),
            });
        };
        let (key, text) = (key.trim(), text.trim());
        let value = match toml::from_str::<toml::Table>(&format!("v = {text}")) {
            Ok(mut table) => table.remove("v").map_or(Value::Null, toml_to_json),
            Err(_) => Value::String(text.to_owned()),
        };
        self.set(key, value, &format!("{origin} {key}"))
    }

    /// Adds preset `name`'s layers ([`super::presets`]), their keys reported as `preset NAME`.
    pub fn add_preset(&mut self, name: &str) -> Result<()> {
        let origin = super::presets::preset_origin(name);
        for layer in super::presets::preset_layers(name)? {
            self.add_toml(layer, &origin)?;
        }
        Ok(())
    }

    /// The origin of the layer that last set `key` (a leaf), if any did.
    pub fn origin(&self, key: &str) -> Option<&str> {
        self.origins.iter().rev().find(|(k, _)| k == key).map(|(_, o)| o.as_str())
    }

    /// Whether any layer set `key` or a key below it (`agent` is set by `agent.eta`).
    pub fn is_set(&self, key: &str) -> bool {
        self.origins.iter().any(|(k, _)| k == key || k.starts_with(&format!("{key}.")))
    }

    /// The dotted keys set by some layer, each once, in the order first set.
    pub fn keys(&self) -> Vec<&str> {
        let mut keys: Vec<&str> = Vec::new();
        for (k, _) in &self.origins {
            if !keys.contains(&k.as_str()) {
                keys.push(k);
            }
        }
        keys
    }

    /// The merged layers as one nested tree.
    pub fn tree(&self) -> Value {
        Value::Object(self.table.clone())
    }

    /// Deserialises the merged layers into a [`RunConfig`] (the default for every key not set;
    /// `agent.n_inputs`, when no layer set it, is what the robot and the task need,
    /// [`RunConfig::n_inputs`]).
    pub fn build(&self) -> Result<RunConfig> {
        let mut config = self.deserialize()?;
        if !self.is_set("agent.n_inputs") {
            config.agent.n_inputs = config.n_inputs();
        }
        Ok(config)
    }

    fn deserialize(&self) -> Result<RunConfig> {
        serde_path_to_error::deserialize(Value::Object(self.table.clone())).map_err(|e| {
            let key = e.path().to_string();
            let message = e.into_inner().to_string();
            let problem = if message.starts_with("unknown field") {
                KeyProblem::Unknown
            } else if message.starts_with("invalid type") {
                KeyProblem::Type
            } else {
                KeyProblem::Value
            };
            let origin = self.origin_of(&key).unwrap_or("config").to_owned();
            Error::Key { origin, key, problem, message }
        })
    }

    /// Which layer set `key` (or the nearest key above or below it) last.
    fn origin_of(&self, key: &str) -> Option<&str> {
        let related =
            |k: &str| k == key || key.starts_with(&format!("{k}.")) || k.starts_with(&format!("{key}."));
        self.origins.iter().rev().find(|(k, _)| related(k)).map(|(_, o)| o.as_str())
    }
}

/// Merges `from` into `into` (tables recursively, anything else replaced), appending the dotted
/// key of every leaf set to `leaves`.
fn merge(into: &mut Map<String, Value>, from: Map<String, Value>, prefix: &str, leaves: &mut Vec<String>) {
    for (key, value) in from {
        let path = if prefix.is_empty() { key.clone() } else { format!("{prefix}.{key}") };
        match (into.get_mut(&key), value) {
            (Some(Value::Object(existing)), Value::Object(table)) => merge(existing, table, &path, leaves),
            (_, Value::Object(table)) => {
                let mut fresh = Map::new();
                merge(&mut fresh, table, &path, leaves);
                into.insert(key, Value::Object(fresh));
            }
            (_, leaf) => {
                into.insert(key, leaf);
                leaves.push(path);
            }
        }
    }
}

/// A TOML value as the layers' JSON-like tree.
fn toml_to_json(value: toml::Value) -> Value {
    serde_json::to_value(value).unwrap_or(Value::Null)
}

/// 1-based line and column of byte offset `at` in `text`.
fn line_column(text: &str, at: usize) -> (usize, usize) {
    let before = &text[..at.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

#[cfg(test)]
mod tests {
    use serde_json::json;

    use super::*;

    #[test]
    fn later_layers_win_key_by_key() {
        let mut layers = ConfigLayers::new();
        layers.add_toml("steps = 5\n[agent]\nn_clusters = 20\neta = 0.02\n", "a.toml").unwrap();
        layers.set("agent.n_clusters", json!(40), "--clusters").unwrap();
        let c = layers.build().unwrap();
        assert_eq!((c.steps, c.agent.n_clusters, c.agent.eta), (5, 40, 0.02));
        assert!(layers.is_set("agent") && layers.is_set("agent.eta") && !layers.is_set("grid"));
        let mut keys = layers.keys();
        keys.sort_unstable();
        assert_eq!(keys, ["agent.eta", "agent.n_clusters", "steps"], "each key once");
    }

    #[test]
    fn assignments_read_toml_values_and_bare_words() {
        let mut layers = ConfigLayers::new();
        layers.set_assignment("agent.policy=softmax", "--set").unwrap();
        layers.set_assignment("agent.temperature = 0.5", "--set").unwrap();
        layers.set_assignment("env.robot={ preset = \"disc\" }", "--set").unwrap();
        let c = layers.build().unwrap();
        assert_eq!(c.agent.policy, sonarq_learn::PolicyKind::Softmax);
        assert_eq!(c.agent.temperature, 0.5);
        assert_eq!(c.env.robot, sonarq_sim::RobotConfig::preset("disc").unwrap());
    }

    #[test]
    fn errors_name_the_layer_the_key_and_the_problem() {
        let mut layers = ConfigLayers::new();
        layers.set_assignment("agent.etaa=0.1", "--set").unwrap();
        let Error::Key { origin, key, problem, .. } = layers.build().unwrap_err() else { panic!() };
        assert_eq!(
            (origin.as_str(), key.as_str(), problem),
            ("--set agent.etaa", "agent.etaa", KeyProblem::Unknown)
        );
        let mut layers = ConfigLayers::new();
        layers.set("agent.n_clusters", json!("many"), "keyword").unwrap();
        let err = layers.build().unwrap_err();
        assert!(matches!(&err, Error::Key { problem: KeyProblem::Type, .. }), "{err}");
        assert!(err.to_string().starts_with("keyword: `agent.n_clusters`:"), "{err}");
        let mut layers = ConfigLayers::new();
        layers.set("learner", json!("dqn"), "--learner").unwrap();
        let err = layers.build().unwrap_err();
        assert!(matches!(&err, Error::Key { problem: KeyProblem::Value, .. }), "{err}");
        assert!(layers.set("agent..eta", json!(1), "x").is_err(), "an empty key part");
        assert!(layers.set_assignment("agent.eta", "--set").is_err(), "no `=`");
    }

    #[test]
    fn a_file_layer_reports_line_and_column() {
        let mut layers = ConfigLayers::new();
        let err = layers.add_toml("steps = 5\n[env.sonar]\nrayz = 3\n", "c.toml").unwrap_err().to_string();
        assert!(err.starts_with("c.toml:3:"), "{err}");
    }
}
