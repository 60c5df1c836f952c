//! [`RecordStats`]: what a recording holds.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// What a recording holds, returned by [`crate::Recorder::finish`].
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct RecordStats {
    /// Messages written per topic (every topic of the log, zeros included).
    pub messages_per_topic: BTreeMap<String, u64>,
    /// All messages.
    pub messages: u64,
    /// Policy steps recorded (steps selected by [`crate::RecordConfig::every`]).
    pub recorded_steps: u64,
    /// Chunks in the file (0 until the file is finished).
    pub chunks: u64,
    /// File size, bytes (at finish: the whole file; before: what has reached the OS so far).
    pub bytes: u64,
}
