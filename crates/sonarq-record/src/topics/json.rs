//! Pieces of sonarq's own JSON channels: the timestamp and its JSON Schema.

use serde::Serialize;
use serde_json::{Value, json};

use crate::error::Result;

/// A timestamp as Foxglove reads it in JSON: whole seconds and nanoseconds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub(crate) struct JsonTime {
    pub sec: u64,
    pub nsec: u32,
}

impl JsonTime {
    /// `ns` nanoseconds split into seconds and nanoseconds.
    pub(crate) fn from_ns(ns: u64) -> Self {
        Self { sec: ns / 1_000_000_000, nsec: (ns % 1_000_000_000) as u32 }
    }
}

/// The JSON Schema of a [`JsonTime`], as Foxglove's own schemas spell `time`.
pub(crate) fn time_schema(description: &str) -> Value {
    json!({
        "type": "object",
        "title": "time",
        "properties": {
            "sec": { "type": "integer", "minimum": 0 },
            "nsec": { "type": "integer", "minimum": 0, "maximum": 999_999_999 }
        },
        "required": ["sec", "nsec"],
        "description": description
    })
}

/// Encodes `msg` as JSON into `buf` (cleared first). Non-finite numbers become `null`.
pub(crate) fn encode_json<T: Serialize + ?Sized>(buf: &mut Vec<u8>, msg: &T) -> Result<()> {
    buf.clear();
    serde_json::to_writer(buf, msg)?;
    Ok(())
}
