//! [`RecordConfig`]: how much of a run goes into the log, and how the file is chunked.

use serde::{Deserialize, Serialize};

use crate::error::{RecordError, Result};

/// Default simulated action rate: 10 policy steps per simulated second.
pub const DEFAULT_ACTIONS_PER_SECOND: f64 = 10.0;
/// Default chunk bound: 256 KiB of uncompressed messages.
pub const DEFAULT_CHUNK_BYTES: u64 = 256 * 1024;

/// Chunk compression.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Compression {
    /// zstd (default): the smallest files; Foxglove reads it.
    #[default]
    Zstd,
    /// lz4: faster, larger.
    Lz4,
    /// No compression.
    None,
}

/// How much of a run goes into `run.mcap`, and how.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RecordConfig {
    /// Record every `every`-th policy step (steps with `step % every == 0`); 1 = every step,
    /// 0 = no recording at all (no `Recorder`, see [`crate::Recorder::create_if_enabled`]).
    /// Events, recovery poses and metrics are recorded whatever this is.
    pub every: u64,
    /// Publish `/robot/path` every this many *recorded* steps (0 = never; default 50).
    pub path_every: u64,
    /// Positions in `/robot/path`: the last this many positions, one per policy step and one per
    /// recovery move (2 ..= 100 000; default 1000).
    pub path_points: usize,
    /// Simulated policy steps per second; sets the log time (default 10; (0, 1e9]).
    pub actions_per_second: f64,
    /// Uncompressed chunk bound, bytes (1 KiB ..= 64 MiB; default 256 KiB).
    pub chunk_bytes: u64,
    /// Chunk compression (default zstd).
    pub compression: Compression,
    /// End the current chunk after each `/metrics` message, so a killed run loses at most the
    /// steps since the last window (default true).
    pub flush_on_metrics: bool,
}

impl Default for RecordConfig {
    fn default() -> Self {
        Self {
            every: 1,
            path_every: 50,
            path_points: 1000,
            actions_per_second: DEFAULT_ACTIONS_PER_SECOND,
            chunk_bytes: DEFAULT_CHUNK_BYTES,
            compression: Compression::Zstd,
            flush_on_metrics: true,
        }
    }
}

impl RecordConfig {
    /// Whether recording is on (`every > 0`).
    pub fn is_enabled(&self) -> bool {
        self.every > 0
    }

    /// Whether policy step `step` is recorded.
    pub fn records(&self, step: u64) -> bool {
        self.every > 0 && step.is_multiple_of(self.every)
    }

    /// Simulated nanoseconds per policy step, `round(1e9 / actions_per_second)`.
    pub fn step_ns(&self) -> u64 {
        (1e9 / self.actions_per_second).round() as u64
    }

    /// Checks every field; the error names the first bad one and its value.
    pub fn validate(&self) -> Result<()> {
        let bad = |field, value: String, reason| Err(RecordError::InvalidConfig { field, value, reason });
        let aps = self.actions_per_second;
        if !(aps.is_finite() && aps > 0.0 && aps <= 1e9) {
            return bad("RecordConfig::actions_per_second", aps.to_string(), "must be in (0, 1e9]");
        }
        if !(1024..=64 * 1024 * 1024).contains(&self.chunk_bytes) {
            return bad(
                "RecordConfig::chunk_bytes",
                self.chunk_bytes.to_string(),
                "must be in 1 KiB ..= 64 MiB",
            );
        }
        if self.path_every > 0 && !(2..=100_000).contains(&self.path_points) {
            return bad(
                "RecordConfig::path_points",
                self.path_points.to_string(),
                "must be in 2 ..= 100000 while path_every > 0",
            );
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_config_is_valid_and_records_every_step() {
        let c = RecordConfig::default();
        c.validate().expect("default is valid");
        assert!(c.records(0) && c.records(1) && c.records(12345), "every = 1 records all");
        assert_eq!(c.step_ns(), 100_000_000, "10 actions per second is 100 ms per step");
    }

    #[test]
    fn every_k_records_multiples_of_k_and_zero_records_nothing() {
        let c = RecordConfig { every: 5, ..RecordConfig::default() };
        let recorded: Vec<u64> = (0..12).filter(|&s| c.records(s)).collect();
        assert_eq!(recorded, vec![0, 5, 10], "every 5th step");
        let off = RecordConfig { every: 0, ..RecordConfig::default() };
        assert!(!off.is_enabled() && !off.records(0), "0 is off");
    }

    #[test]
    fn validation_names_the_field_and_value() {
        let cases = [
            (RecordConfig { actions_per_second: 0.0, ..RecordConfig::default() }, "actions_per_second", "0"),
            (
                RecordConfig { actions_per_second: f64::NAN, ..RecordConfig::default() },
                "actions_per_second",
                "NaN",
            ),
            (
                RecordConfig { actions_per_second: 2e9, ..RecordConfig::default() },
                "actions_per_second",
                "2000000000",
            ),
            (RecordConfig { chunk_bytes: 10, ..RecordConfig::default() }, "chunk_bytes", "10"),
            (RecordConfig { path_points: 1, ..RecordConfig::default() }, "path_points", "1"),
        ];
        for (config, field, value) in cases {
            let err = config.validate().expect_err("invalid");
            let RecordError::InvalidConfig { field: f, value: v, .. } = &err else { panic!("{err}") };
            assert!(f.ends_with(field), "{f} names {field}");
            assert_eq!(v, value, "value of {field}");
        }
        let no_path = RecordConfig { path_every: 0, path_points: 0, ..RecordConfig::default() };
        no_path.validate().expect("path_points is free while the path is off");
    }
}
