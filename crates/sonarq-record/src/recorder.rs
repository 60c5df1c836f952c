//! [`Recorder`]: one run's `run.mcap` — the message builder ([`Topics`]) writing to an MCAP file
//! ([`McapSink`]), with the run's metadata, statistics and crash safety.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Serialize;

use crate::config::RecordConfig;
use crate::error::{RecordError, Result};
use crate::input::{Event, GoalMarker, MapGrid, SceneInfo, StepRecord};
use crate::mcap_sink::McapSink;
use crate::stats::RecordStats;
use crate::topics::Topics;

/// Writes one run's `run.mcap`. Topics: [`crate::topics`]; time: [`crate::time`]; crash safety:
/// [`crate::mcap_sink`].
///
/// # Example
/// ```
/// use sonarq_record::{Recorder, RecordConfig, SceneInfo, SonarInfo, StepRecord};
/// let dir = tempfile::tempdir().unwrap();
/// let scene = SceneInfo {
///     world_name: "box".into(),
///     segments: vec![[0.0, 0.0, 4.0, 0.0], [4.0, 0.0, 4.0, 4.0]],
///     footprint: vec![[0.2, 0.2], [-0.2, 0.2], [-0.2, -0.2], [0.2, -0.2]],
///     sonars: vec![SonarInfo { x: 0.2, y: 0.0, heading_rad: 0.0, beam_width_rad: 0.26, rays: 3, max_range_m: 5.0 }],
///     movers: Vec::new(),
/// };
/// let path = dir.path().join("run.mcap");
/// let mut rec = Recorder::create_if_enabled(&path, &RecordConfig::default(), &scene)?.expect("every = 1");
/// rec.record_step(&StepRecord {
///     step: 0, pose: [1.0, 1.0, 0.0], ray_ranges: &[2.9, f64::INFINITY, 3.1],
///     readings_m: &[2.9], x: &[0.42], cluster: 4, action: 0, td_error: None,
///     q_row: &[0.1, -0.05, 0.0], reward: 0.0, movers: &[],
/// })?;
/// let stats = rec.finish()?;
/// assert_eq!(stats.messages_per_topic["/sonar/0"], 1);
/// # Ok::<(), sonarq_record::RecordError>(())
/// ```
#[derive(Debug)]
pub struct Recorder {
    topics: Topics,
    sink: McapSink,
}

impl Recorder {
    /// A recorder for `config`, or `None` when recording is off (`every == 0`): the caller keeps
    /// an `Option<Recorder>` and records through it with `if let Some(rec) = &mut rec`.
    pub fn create_if_enabled(path: &Path, config: &RecordConfig, scene: &SceneInfo) -> Result<Option<Self>> {
        config.validate()?;
        if config.is_enabled() { Self::create(path, config, scene).map(Some) } else { Ok(None) }
    }

    /// Creates (truncating) the MCAP file at `path` and writes the scene at t = 0.
    ///
    /// `config.every` must be ≥ 1 (use [`Recorder::create_if_enabled`] to honour 0).
    pub fn create(path: &Path, config: &RecordConfig, scene: &SceneInfo) -> Result<Self> {
        config.validate()?;
        if !config.is_enabled() {
            return Err(RecordError::InvalidConfig {
                field: "RecordConfig::every",
                value: "0".into(),
                reason: "0 turns recording off: use Recorder::create_if_enabled",
            });
        }
        let mut sink = McapSink::create(path, config.compression, config.chunk_bytes)?;
        let topics = Topics::start(config, scene, &mut sink)?;
        sink.write_metadata("sonarq", run_metadata(config, scene))?;
        Ok(Self { topics, sink })
    }

    /// The configuration this recorder runs with.
    pub fn config(&self) -> &RecordConfig {
        self.topics.config()
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        self.sink.path()
    }

    /// Log time of policy step `step`, ns: `(step + 1) · dt`.
    pub fn step_time_ns(&self, step: u64) -> u64 {
        self.topics.clock().step_time_ns(step)
    }

    /// Offers one policy step; returns whether it was recorded. See [`Topics::step`].
    pub fn record_step(&mut self, rec: &StepRecord<'_>) -> Result<bool> {
        self.topics.step(&mut self.sink, rec)
    }

    /// Logs the robot's pose after each recovery move that followed step `step`, on `/tf` at
    /// sub-step times. See [`Topics::recovery`].
    pub fn record_recovery(&mut self, step: u64, poses: &[[f64; 3]]) -> Result<()> {
        self.topics.recovery(&mut self.sink, step, poses)
    }

    /// Logs the other robots of a run of several after step `step` (robot `k + 1` at
    /// `poses[k]`) on `/tf` and `/robots`. See [`Topics::robots`].
    pub fn record_robots(&mut self, step: u64, poses: &[[f64; 3]]) -> Result<()> {
        self.topics.robots(&mut self.sink, step, poses)
    }

    /// Logs an event on `/events` (whatever [`RecordConfig::every`] is).
    pub fn record_event(&mut self, event: &Event) -> Result<()> {
        self.topics.event(&mut self.sink, event)
    }

    /// Logs the occupancy map on `/map` at the time of `last_step`. See [`Topics::map`].
    pub fn record_map(&mut self, last_step: u64, map: &MapGrid<'_>) -> Result<()> {
        self.topics.map(&mut self.sink, last_step, map)
    }

    /// Logs the goal task's current goal on `/goal` at the time of `step`. See [`Topics::goal`].
    pub fn record_goal(&mut self, step: u64, goal: &GoalMarker) -> Result<()> {
        self.topics.goal(&mut self.sink, step, goal)
    }

    /// Logs one window's figures — any row that serialises to a JSON object — on `/metrics` at
    /// the time of `last_step`; then, with [`RecordConfig::flush_on_metrics`], flushes. See
    /// [`Topics::metrics`].
    pub fn record_metrics(&mut self, last_step: u64, row: &impl Serialize) -> Result<()> {
        self.topics.metrics(&mut self.sink, last_step, row)?;
        if self.topics.config().flush_on_metrics {
            self.flush()?;
        }
        Ok(())
    }

    /// Ends the current chunk and hands everything written so far to the OS: after this, a
    /// killed process leaves a file whose messages up to here all read back.
    pub fn flush(&mut self) -> Result<()> {
        self.sink.flush()
    }

    /// Counts so far (`bytes`: what has reached the OS; the summary is not written yet).
    pub fn stats(&self) -> RecordStats {
        let mut stats = self.topics.counts();
        stats.bytes = self.sink.bytes_so_far();
        stats
    }

    /// Writes the last path, the summary and the footer, fsyncs the file, and returns what the
    /// file holds. Any failure on the way is returned.
    pub fn finish(mut self) -> Result<RecordStats> {
        self.finish_inner()
    }

    fn finish_inner(&mut self) -> Result<RecordStats> {
        // Finish the file whatever failed before, then report the first error.
        let last_path = self.topics.finish(&mut self.sink);
        let summary = self.sink.finish();
        last_path?;
        let summary = summary?;
        let mut stats = self.topics.counts();
        stats.bytes = summary.bytes;
        stats.chunks = summary.chunks;
        Ok(stats)
    }
}

impl Drop for Recorder {
    /// Finishes the file if [`Recorder::finish`] was not called; errors are lost (call `finish`).
    fn drop(&mut self) {
        if !self.sink.is_finished() {
            let _ = self.finish_inner();
        }
    }
}

/// The `sonarq` metadata record: world, time base and density.
fn run_metadata(config: &RecordConfig, scene: &SceneInfo) -> BTreeMap<String, String> {
    BTreeMap::from([
        ("world".to_owned(), scene.world_name.clone()),
        ("actions_per_second".to_owned(), config.actions_per_second.to_string()),
        ("every".to_owned(), config.every.to_string()),
        ("sonars".to_owned(), scene.sonars.len().to_string()),
        ("time".to_owned(), "simulated: step s at (s + 1) / actions_per_second seconds".to_owned()),
        ("no_echo".to_owned(), "LaserScan ranges are NaN for a ray with no echo".to_owned()),
        ("writer".to_owned(), concat!("sonarq-record ", env!("CARGO_PKG_VERSION")).to_owned()),
    ])
}
