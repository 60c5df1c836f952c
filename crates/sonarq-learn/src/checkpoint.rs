//! Agent checkpoints: versioned JSON with everything needed to continue a run exactly.

use std::path::Path;

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::agent::Agent;
use crate::config::AgentConfig;
use crate::error::{LearnError, Result};
use crate::kohonen::KohonenLayer;
use crate::qtable::QTable;
use sonarq_io::write_atomic;

/// The `format` field of every checkpoint.
pub const CHECKPOINT_FORMAT: &str = "sonarq-agent";
/// The checkpoint format version this build reads and writes.
pub const CHECKPOINT_VERSION: u64 = 1;

/// The on-disk layout (JSON). Matrices are lists of rows.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct CheckpointFile {
    format: String,
    version: u64,
    config: AgentConfig,
    /// N rows of L.
    weights: Vec<Vec<f64>>,
    /// N rows of M.
    q: Vec<Vec<f64>>,
    /// N rows of M.
    traces: Vec<Vec<f64>>,
    /// `[cluster, action]` of the trial's previous step, or null.
    previous: Option<[usize; 2]>,
    rng: ChaCha8Rng,
}

impl Agent {
    /// The checkpoint as JSON text.
    pub fn to_checkpoint_json(&self) -> String {
        let file = CheckpointFile {
            format: CHECKPOINT_FORMAT.to_owned(),
            version: CHECKPOINT_VERSION,
            config: self.config().clone(),
            weights: self.weights(),
            q: self.q(),
            traces: self.traces(),
            previous: self.previous().map(|(k, a)| [k, a]),
            rng: self.rng().clone(),
        };
        let mut text = serde_json::to_string_pretty(&file)
            .unwrap_or_else(|e| unreachable!("a checkpoint of plain numbers always serialises: {e}"));
        text.push('\n');
        text
    }

    /// Writes the checkpoint to `path` atomically (temp file, fsync, rename).
    pub fn save(&self, path: &Path) -> Result<()> {
        write_atomic(path, self.to_checkpoint_json().as_bytes())
            .map_err(|source| LearnError::Io { path: path.to_owned(), source })
    }

    /// Reads a checkpoint written by [`Agent::save`].
    pub fn load(path: &Path) -> Result<Self> {
        Self::from_checkpoint_json(&read_checkpoint(path)?, path)
    }

    /// Parses checkpoint text; `path` only labels errors. Checks format, version, config,
    /// shapes, finiteness, trace range and the previous (cluster, action).
    pub fn from_checkpoint_json(text: &str, path: &Path) -> Result<Self> {
        let bad = |reason: String| LearnError::Checkpoint { path: path.to_owned(), reason };
        let value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| bad(format!("not valid JSON ({e})")))?;
        if value.get("format").and_then(serde_json::Value::as_str) != Some(CHECKPOINT_FORMAT) {
            return Err(bad(format!("missing or wrong `format` (expected \"{CHECKPOINT_FORMAT}\")")));
        }
        let version = value.get("version").and_then(serde_json::Value::as_u64);
        match version {
            Some(CHECKPOINT_VERSION) => {}
            Some(found) => {
                return Err(LearnError::CheckpointVersion {
                    path: path.to_owned(),
                    found,
                    supported: CHECKPOINT_VERSION,
                });
            }
            None => return Err(bad("missing or non-integer `version`".to_owned())),
        }
        let file: CheckpointFile = serde_json::from_value(value).map_err(|e| bad(e.to_string()))?;
        let in_file = |e: LearnError| bad(e.to_string());
        file.config.validate().map_err(in_file)?;
        let c = &file.config;
        let layer = KohonenLayer::from_rows(&file.weights, c.n_inputs).map_err(in_file)?;
        if layer.n_clusters() != c.n_clusters {
            return Err(bad(format!(
                "`weights` has {} rows, config says n_clusters = {}",
                layer.n_clusters(),
                c.n_clusters
            )));
        }
        let mut table = QTable::zeros(c.n_clusters, c.n_actions);
        table.set_q_rows(&file.q).map_err(in_file)?;
        table.set_trace_rows(&file.traces).map_err(in_file)?;
        let previous = match file.previous {
            Some([k, a]) if k < c.n_clusters && a < c.n_actions => Some((k, a)),
            Some([k, a]) => return Err(bad(format!("`previous` = [{k}, {a}] is out of range"))),
            None => None,
        };
        Ok(Agent::from_parts(file.config, layer, table, previous, file.rng))
    }
}

/// The text of a checkpoint file; a read failure names the file.
pub(crate) fn read_checkpoint(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|source| LearnError::Io { path: path.to_owned(), source })
}
