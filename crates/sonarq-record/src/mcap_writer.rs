//! `run.mcap`: a chunked, compressed MCAP log of a training run that Foxglove opens as it is.
//!
//! # Topics
//!
//! | topic | schema | when |
//! |---|---|---|
//! | `/world` | `foxglove.SceneUpdate` | once at t = 0: walls (`LINE_LIST`, frame `world`), robot outline (`LINE_LOOP`, frame `robot`) |
//! | `/tf` | `foxglove.FrameTransform` | `world → robot` every recorded step; `robot → sonar_i` at t = 0 and again with each path update |
//! | `/sonar/<i>` | `foxglove.LaserScan` | every recorded step, frame `sonar_<i>`, the cone's rays from −beam/2 to +beam/2 |
//! | `/robot/path` | `foxglove.SceneUpdate` | every [`RecordConfig::path_every`] recorded steps and at finish: the last [`RecordConfig::path_points`] positions (`LINE_STRIP`) |
//! | `/events` | `foxglove.Log` | every event: failures (WARNING), recoveries (INFO), external resets (ERROR) |
//! | `/agent` | `sonarq.AgentStep` | every recorded step: step, cluster, action, TD error, Q row, reward |
//! | `/metrics` | `sonarq.WindowMetrics` | every window |
//!
//! # Time
//!
//! Log time is *simulated* time: policy step `s` is logged at `(s + 1) · dt` with
//! `dt = 1e9 / actions_per_second` ns (10 actions per second by default, so 100 ms per step); the
//! once-at-start messages are at t = 0. Message `timestamp` fields equal the log time. On each
//! channel log times strictly increase: a message that would share (or precede) the previous
//! one's time on its channel is moved 1 ns after it (the eight start-up transforms on `/tf` are at
//! 0, 1, …, 7 ns; two events of the same step are 1 ns apart).
//!
//! # Crash safety
//!
//! Messages go into chunks of at most [`RecordConfig::chunk_bytes`] uncompressed bytes; a full
//! chunk is compressed and written to the file at once, and [`Recorder::flush`] (also run after
//! every window with [`RecordConfig::flush_on_metrics`]) ends the current chunk early. If the
//! process dies (SIGKILL, power is another matter: only [`Recorder::finish`] fsyncs), every chunk
//! written so far stays readable by a linear reader that tolerates a missing footer, e.g. `mcap`'s
//! `MessageStream` with `Options::IgnoreEndMagic`, or `mcap recover`. [`Recorder::finish`] writes
//! the summary and footer and returns the first error it meets; dropping a `Recorder` without
//! finishing tries to finish too, but cannot report a failure.

use std::collections::{BTreeMap, VecDeque};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use mcap::records::{MessageHeader, Metadata};
use serde::{Deserialize, Serialize};

use crate::error::{RecordError, Result};
use crate::input::{Event, EventKind, SceneInfo, StepRecord, WindowMetrics};
use crate::schemas::{
    self as sch, Color, LinePrimitive, Pose, Quaternion, SceneEntity, SceneUpdate, Time, Vec3,
};

/// Default simulated action rate: 10 policy steps per simulated second.
pub const DEFAULT_ACTIONS_PER_SECOND: f64 = 10.0;
/// Default chunk bound: 256 KiB of uncompressed messages.
pub const DEFAULT_CHUNK_BYTES: u64 = 256 * 1024;

/// Topic of the static scene.
pub const TOPIC_WORLD: &str = "/world";
/// Topic of the transforms.
pub const TOPIC_TF: &str = "/tf";
/// Topic of the recent path.
pub const TOPIC_PATH: &str = "/robot/path";
/// Topic of failures, recoveries and external resets.
pub const TOPIC_EVENTS: &str = "/events";
/// Topic of the agent's per-step state.
pub const TOPIC_AGENT: &str = "/agent";
/// Topic of the per-window metrics.
pub const TOPIC_METRICS: &str = "/metrics";
/// The fixed frame.
pub const FRAME_WORLD: &str = "world";
/// The robot's body frame.
pub const FRAME_ROBOT: &str = "robot";

/// Topic of sonar `i`'s scans: `/sonar/<i>`.
pub fn sonar_topic(i: usize) -> String {
    format!("/sonar/{i}")
}

/// Frame of sonar `i`: `sonar_<i>`.
pub fn sonar_frame(i: usize) -> String {
    format!("sonar_{i}")
}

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
    /// 0 = no recording at all (no `Recorder`, see [`Recorder::create_if_enabled`]). Events and
    /// metrics are recorded whatever this is.
    pub every: u64,
    /// Publish `/robot/path` every this many *recorded* steps (0 = never; default 50).
    pub path_every: u64,
    /// Positions in `/robot/path`: the last this many policy steps (2 ..= 100 000; default 1000).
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

/// What a recording holds, returned by [`Recorder::finish`].
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct RecordStats {
    /// Messages written per topic (every topic of the file, zeros included).
    pub messages_per_topic: BTreeMap<String, u64>,
    /// All messages.
    pub messages: u64,
    /// Policy steps recorded (steps selected by [`RecordConfig::every`]).
    pub recorded_steps: u64,
    /// Chunks in the file.
    pub chunks: u64,
    /// File size, bytes (at finish: the whole file; before: what has reached the OS so far).
    pub bytes: u64,
}

/// Per-channel bookkeeping.
#[derive(Debug)]
struct Chan {
    id: u16,
    topic: String,
    last_time: Option<u64>,
    sequence: u32,
    count: u64,
}

// Indexes into `Recorder::chans`; sonar `i` is `SONAR0 + i`.
const WORLD: usize = 0;
const TF: usize = 1;
const PATH: usize = 2;
const EVENTS: usize = 3;
const AGENT: usize = 4;
const METRICS: usize = 5;
const SONAR0: usize = 6;

/// Wall colour in `/world` (near-black) and their thickness, metres.
const WALL_COLOR: Color = Color { r: 0.1, g: 0.1, b: 0.1, a: 1.0 };
const WALL_THICKNESS_M: f64 = 0.03;
const ROBOT_COLOR: Color = Color { r: 0.95, g: 0.55, b: 0.05, a: 1.0 };
const ROBOT_THICKNESS_M: f64 = 0.02;
const PATH_COLOR: Color = Color { r: 0.15, g: 0.45, b: 0.95, a: 1.0 };
const PATH_THICKNESS_M: f64 = 0.02;

// Stored precision. Sonar ranges and the robot's position: 0.1 mm (far below any sonar's
// resolution); the heading quaternion's components: 1e-6 (about 2 µrad); the path: 1 mm. The
// agent's values, the metrics and the static scene are stored exactly. Short numbers make the
// JSON shorter and far more compressible.
const LENGTH_STEPS_PER_M: f64 = 1e4;
const UNIT_STEPS: f64 = 1e6;
const PATH_STEPS_PER_M: f64 = 1e3;

/// `v` rounded to a multiple of `1 / steps`. Dividing by the exact power of ten (rather than
/// multiplying by its inexact inverse) gives the double nearest the decimal, whose shortest
/// representation, the one JSON gets, is that short decimal.
fn quantize(v: f64, steps: f64) -> f64 {
    let q = (v * steps).round() / steps;
    // Only a magnitude near f64::MAX overflows here; keep such a value as it is.
    if q.is_finite() { q } else { v }
}

struct SonarLayout {
    frame: String,
    offset: usize,
    rays: usize,
    half_beam: f64,
    x: f64,
    y: f64,
    heading: f64,
}

/// Writes one run's `run.mcap`. See the [module docs](self) for topics, time and crash safety.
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
/// };
/// let path = dir.path().join("run.mcap");
/// let mut rec = Recorder::create_if_enabled(&path, &RecordConfig::default(), &scene)?.expect("every = 1");
/// rec.record_step(&StepRecord {
///     step: 0, pose: [1.0, 1.0, 0.0], ray_ranges: &[2.9, 3.0, 3.1],
///     cluster: 4, action: 0, td_error: None, q_row: &[0.1, -0.05, 0.0], reward: 0.0,
/// })?;
/// let stats = rec.finish()?;
/// assert_eq!(stats.messages_per_topic["/sonar/0"], 1);
/// # Ok::<(), sonarq_record::RecordError>(())
/// ```
pub struct Recorder {
    writer: Option<mcap::Writer<BufWriter<File>>>,
    path: PathBuf,
    config: RecordConfig,
    step_ns: u64,
    chans: Vec<Chan>,
    sonars: Vec<SonarLayout>,
    total_rays: usize,
    path_buf: VecDeque<[f64; 2]>,
    path_dirty: bool,
    recorded_steps: u64,
    last_step_time: u64,
    scratch: Vec<u8>,
    ranges: Vec<f64>,
}

impl std::fmt::Debug for Recorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Recorder")
            .field("path", &self.path)
            .field("config", &self.config)
            .field("recorded_steps", &self.recorded_steps)
            .field("finished", &self.writer.is_none())
            .finish_non_exhaustive()
    }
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
    /// The file is written in place, not through a temporary file: a run that dies keeps what it
    /// wrote. `config.every` must be ≥ 1 (use [`Recorder::create_if_enabled`] to honour 0).
    pub fn create(path: &Path, config: &RecordConfig, scene: &SceneInfo) -> Result<Self> {
        config.validate()?;
        if !config.is_enabled() {
            return Err(RecordError::InvalidConfig {
                field: "RecordConfig::every",
                value: "0".into(),
                reason: "0 turns recording off: use Recorder::create_if_enabled",
            });
        }
        validate_scene(scene)?;

        let file = File::create(path).map_err(|e| RecordError::io(path, e))?;
        let compression = match config.compression {
            Compression::Zstd => Some(mcap::Compression::Zstd),
            Compression::Lz4 => Some(mcap::Compression::Lz4),
            Compression::None => None,
        };
        let mut writer = mcap::WriteOptions::new()
            .compression(compression)
            .chunk_size(Some(config.chunk_bytes))
            // The training loop is the busy thread; compress on it rather than spawn workers.
            .compression_threads(0)
            .library(concat!("sonarq-record ", env!("CARGO_PKG_VERSION"), " (mcap-rs)"))
            .create(BufWriter::with_capacity(64 * 1024, file))?;

        let chans = add_channels(&mut writer, config, scene)?;
        let (sonars, total_rays) = sonar_layouts(scene);

        let mut rec = Self {
            writer: Some(writer),
            path: path.to_path_buf(),
            config: config.clone(),
            step_ns: config.step_ns(),
            chans,
            sonars,
            total_rays,
            path_buf: VecDeque::with_capacity(if config.path_every > 0 { config.path_points } else { 0 }),
            path_dirty: false,
            recorded_steps: 0,
            last_step_time: 0,
            scratch: Vec::with_capacity(4096),
            ranges: Vec::new(),
        };
        rec.write_world(scene)?;
        rec.write_sonar_transforms(0)?;
        Ok(rec)
    }

    /// The configuration this recorder runs with.
    pub fn config(&self) -> &RecordConfig {
        &self.config
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Log time of policy step `step`, ns: `(step + 1) · dt`.
    pub fn step_time_ns(&self, step: u64) -> u64 {
        step.saturating_add(1).saturating_mul(self.step_ns)
    }

    /// Offers one policy step; returns whether it was recorded (see [`RecordConfig::every`]).
    ///
    /// Call it for every step: unrecorded steps still extend `/robot/path`. Of a step that is
    /// not recorded only `step` and `pose` are read, so its `ray_ranges` may be empty (no need to
    /// cast the rays). A non-finite pose or ray range, or a `ray_ranges` whose length is not the
    /// scene's total ray count, is an error and nothing of the step is written. Non-finite agent
    /// values are written as `null`.
    pub fn record_step(&mut self, rec: &StepRecord<'_>) -> Result<bool> {
        if let Some(i) = rec.pose.iter().position(|v| !v.is_finite()) {
            return Err(RecordError::input(
                format!("StepRecord::pose[{i}]"),
                format!("{} is not finite", rec.pose[i]),
            ));
        }
        if self.config.path_every > 0 {
            if self.path_buf.len() == self.config.path_points {
                self.path_buf.pop_front();
            }
            self.path_buf.push_back([rec.pose[0], rec.pose[1]]);
            self.path_dirty = true;
        }
        if !self.config.records(rec.step) {
            return Ok(false);
        }
        if rec.ray_ranges.len() != self.total_rays {
            return Err(RecordError::input(
                "StepRecord::ray_ranges",
                format!(
                    "has {} values, the scene's sonars have {} rays",
                    rec.ray_ranges.len(),
                    self.total_rays
                ),
            ));
        }
        if let Some(i) = rec.ray_ranges.iter().position(|v| !v.is_finite()) {
            return Err(RecordError::input(
                format!("StepRecord::ray_ranges[{i}]"),
                format!("{} is not finite", rec.ray_ranges[i]),
            ));
        }

        let desired = self.step_time_ns(rec.step);
        let t = self.stamp(TF, desired);
        self.last_step_time = t;
        let [x, y, theta] = rec.pose;
        let tf = sch::FrameTransform {
            timestamp: Time::from_ns(t),
            parent_frame_id: FRAME_WORLD,
            child_frame_id: FRAME_ROBOT,
            translation: Vec3::planar(quantize(x, LENGTH_STEPS_PER_M), quantize(y, LENGTH_STEPS_PER_M)),
            rotation: quantized_yaw(theta),
        };
        self.emit(TF, t, &tf)?;

        for i in 0..self.sonars.len() {
            let Some(s) = self.sonars.get(i) else { break };
            let Some(rays) = rec.ray_ranges.get(s.offset..s.offset + s.rays) else { break };
            self.ranges.clear();
            self.ranges.extend(rays.iter().map(|&r| quantize(r, LENGTH_STEPS_PER_M)));
            if let [only] = self.ranges[..] {
                // Foxglove spaces points by (end − start) / (n − 1): one ray would divide by zero.
                // Two equal ranges at the cone's edges draw the reading as the cone's arc.
                self.ranges.push(only);
            }
            let chan = SONAR0 + i;
            let t = self.stamp(chan, desired);
            let Some(s) = self.sonars.get(i) else { break };
            let scan = sch::LaserScan {
                timestamp: Time::from_ns(t),
                frame_id: &s.frame,
                pose: Pose::IDENTITY,
                start_angle: -s.half_beam,
                end_angle: s.half_beam,
                ranges: &self.ranges,
                intensities: &[],
            };
            encode(&mut self.scratch, &scan)?;
            self.write_scratch(chan, t)?;
        }

        let t = self.stamp(AGENT, desired);
        let agent = sch::AgentStep {
            timestamp: Time::from_ns(t),
            step: rec.step,
            cluster: rec.cluster,
            action: rec.action,
            td_error: rec.td_error,
            q_row: rec.q_row,
            reward: rec.reward,
        };
        self.emit(AGENT, t, &agent)?;

        self.recorded_steps += 1;
        if self.config.path_every > 0 && self.recorded_steps.is_multiple_of(self.config.path_every) {
            self.write_path(desired)?;
        }
        Ok(true)
    }

    /// Logs an event on `/events` (whatever [`RecordConfig::every`] is).
    pub fn record_event(&mut self, event: &Event) -> Result<()> {
        let (level, name, default) = match event.kind {
            EventKind::Failure { bumped, danger } => (
                sch::LOG_WARNING,
                "failure",
                match (bumped, danger) {
                    (true, true) => "failure: bumper and danger zone".to_owned(),
                    (true, false) => "failure: bumper".to_owned(),
                    (false, true) => "failure: danger zone".to_owned(),
                    (false, false) => "failure".to_owned(),
                },
            ),
            EventKind::Recovery { moves } => {
                (sch::LOG_INFO, "recovery", format!("recovered after {moves} moves"))
            }
            EventKind::ExternalReset => (
                sch::LOG_ERROR,
                "external_reset",
                "recovery gave up: robot placed at a random free pose".to_owned(),
            ),
        };
        let text = if event.message.is_empty() { default } else { event.message.clone() };
        let message = format!("step {}: {text}", event.step);
        let t = self.stamp(EVENTS, self.step_time_ns(event.step));
        let log = sch::Log { timestamp: Time::from_ns(t), level, message: &message, name, file: "", line: 0 };
        self.emit(EVENTS, t, &log)
    }

    /// Logs one window's metrics on `/metrics`; then, with [`RecordConfig::flush_on_metrics`],
    /// flushes. Non-finite values are written as `null`.
    pub fn record_metrics(&mut self, metrics: &WindowMetrics) -> Result<()> {
        let t = self.stamp(METRICS, self.step_time_ns(metrics.end_step));
        self.emit(METRICS, t, &sch::TimedMetrics { timestamp: Time::from_ns(t), metrics })?;
        if self.config.flush_on_metrics {
            self.flush()?;
        }
        Ok(())
    }

    /// Ends the current chunk and hands everything written so far to the OS: after this, a
    /// killed process leaves a file whose messages up to here all read back.
    pub fn flush(&mut self) -> Result<()> {
        self.writer_mut()?.flush()?;
        Ok(())
    }

    /// Counts so far (`bytes`: what has reached the OS; the summary is not written yet).
    pub fn stats(&self) -> RecordStats {
        let mut stats = self.counts();
        stats.bytes = std::fs::metadata(&self.path).map_or(0, |m| m.len());
        stats
    }

    /// Writes the last path, the summary and the footer, fsyncs the file, and returns what the
    /// file holds. Any failure on the way is returned.
    pub fn finish(mut self) -> Result<RecordStats> {
        self.finish_inner()
    }

    fn finish_inner(&mut self) -> Result<RecordStats> {
        if self.writer.is_none() {
            return Ok(self.counts());
        }
        let last_path = if self.path_dirty && self.path_buf.len() >= 2 {
            self.write_path(self.last_step_time)
        } else {
            Ok(())
        };
        let Some(mut writer) = self.writer.take() else { return Ok(self.counts()) };
        // Finish the file whatever failed before, then report the first error.
        let summary = writer.finish();
        let file = writer.into_inner().into_inner().map_err(|e| RecordError::io(&self.path, e.into_error()));
        last_path?;
        let summary = summary?;
        let file = file?;
        file.sync_all().map_err(|e| RecordError::io(&self.path, e))?;
        let bytes = file.metadata().map_err(|e| RecordError::io(&self.path, e))?.len();
        let mut stats = self.counts();
        stats.bytes = bytes;
        stats.chunks = summary.chunk_indexes.len() as u64;
        Ok(stats)
    }

    fn counts(&self) -> RecordStats {
        let messages_per_topic: BTreeMap<String, u64> =
            self.chans.iter().map(|c| (c.topic.clone(), c.count)).collect();
        RecordStats {
            messages: messages_per_topic.values().sum(),
            messages_per_topic,
            recorded_steps: self.recorded_steps,
            chunks: 0,
            bytes: 0,
        }
    }

    fn writer_mut(&mut self) -> Result<&mut mcap::Writer<BufWriter<File>>> {
        self.writer.as_mut().ok_or(RecordError::Mcap(mcap::McapError::AttemptedWriteAfterFailure))
    }

    /// The log time for the next message on `chan`: `desired`, or 1 ns after the channel's
    /// previous message if that is not later.
    fn stamp(&mut self, chan: usize, desired: u64) -> u64 {
        let Some(c) = self.chans.get_mut(chan) else { return desired };
        let t = match c.last_time {
            Some(last) if desired <= last => last.saturating_add(1),
            _ => desired,
        };
        c.last_time = Some(t);
        t
    }

    fn emit<T: Serialize>(&mut self, chan: usize, t: u64, msg: &T) -> Result<()> {
        encode(&mut self.scratch, msg)?;
        self.write_scratch(chan, t)
    }

    /// Writes the message encoded in `scratch` on `chan` at log time `t`.
    fn write_scratch(&mut self, chan: usize, t: u64) -> Result<()> {
        let Some(c) = self.chans.get_mut(chan) else {
            return Err(RecordError::input("channel", format!("no channel #{chan}")));
        };
        let header = MessageHeader { channel_id: c.id, sequence: c.sequence, log_time: t, publish_time: t };
        let Some(writer) = self.writer.as_mut() else {
            return Err(RecordError::Mcap(mcap::McapError::AttemptedWriteAfterFailure));
        };
        writer.write_to_known_channel(&header, &self.scratch)?;
        c.sequence = c.sequence.wrapping_add(1);
        c.count += 1;
        Ok(())
    }

    fn write_world(&mut self, scene: &SceneInfo) -> Result<()> {
        let t = self.stamp(WORLD, 0);
        let mut entities = Vec::new();
        if !scene.segments.is_empty() {
            let points = scene
                .segments
                .iter()
                .flat_map(|&[x1, y1, x2, y2]| [Vec3::planar(x1, y1), Vec3::planar(x2, y2)])
                .collect();
            entities.push(SceneEntity::lines(
                Time::from_ns(t),
                FRAME_WORLD,
                "walls",
                false,
                vec![line(sch::LINE_LIST, points, WALL_THICKNESS_M, WALL_COLOR)],
            ));
        }
        if scene.footprint.len() >= 2 {
            let points = scene.footprint.iter().map(|&[x, y]| Vec3::planar(x, y)).collect();
            entities.push(SceneEntity::lines(
                Time::from_ns(t),
                FRAME_ROBOT,
                "robot",
                true,
                vec![line(sch::LINE_LOOP, points, ROBOT_THICKNESS_M, ROBOT_COLOR)],
            ));
        }
        let update = SceneUpdate { deletions: Vec::new(), entities };
        self.emit(WORLD, t, &update)
    }

    /// `robot → sonar_i` for every sonar, at `desired` (bumped per message).
    fn write_sonar_transforms(&mut self, desired: u64) -> Result<()> {
        for i in 0..self.sonars.len() {
            let t = self.stamp(TF, desired);
            let Some(s) = self.sonars.get(i) else { break };
            let tf = sch::FrameTransform {
                timestamp: Time::from_ns(t),
                parent_frame_id: FRAME_ROBOT,
                child_frame_id: &s.frame,
                translation: Vec3::planar(s.x, s.y),
                rotation: Quaternion::yaw(s.heading),
            };
            encode(&mut self.scratch, &tf)?;
            self.write_scratch(TF, t)?;
        }
        Ok(())
    }

    fn write_path(&mut self, desired: u64) -> Result<()> {
        let t = self.stamp(PATH, desired);
        let points = self
            .path_buf
            .iter()
            .map(|&[x, y]| Vec3::planar(quantize(x, PATH_STEPS_PER_M), quantize(y, PATH_STEPS_PER_M)))
            .collect();
        let entity = SceneEntity::lines(
            Time::from_ns(t),
            FRAME_WORLD,
            "path",
            false,
            vec![line(sch::LINE_STRIP, points, PATH_THICKNESS_M, PATH_COLOR)],
        );
        self.emit(PATH, t, &SceneUpdate { deletions: Vec::new(), entities: vec![entity] })?;
        self.path_dirty = false;
        // Re-send the sensor mounts: a viewer that starts mid-file then still has them.
        self.write_sonar_transforms(desired)
    }
}

impl Drop for Recorder {
    /// Finishes the file if [`Recorder::finish`] was not called; errors are lost (call `finish`).
    fn drop(&mut self) {
        if self.writer.is_some() {
            let _ = self.finish_inner();
        }
    }
}

/// Registers the schemas and channels, and writes the run's metadata record.
fn add_channels(
    writer: &mut mcap::Writer<BufWriter<File>>,
    config: &RecordConfig,
    scene: &SceneInfo,
) -> Result<Vec<Chan>> {
    let mut schema_ids = BTreeMap::new();
    for name in [
        sch::FRAME_TRANSFORM,
        sch::LASER_SCAN,
        sch::SCENE_UPDATE,
        sch::LOG,
        sch::AGENT_STEP,
        sch::WINDOW_METRICS,
    ] {
        let text = sch::schema_json(name).map(|s| s.to_string()).unwrap_or_default();
        schema_ids.insert(name, writer.add_schema(name, sch::SCHEMA_ENCODING, text.as_bytes())?);
    }
    let mut chans = Vec::with_capacity(SONAR0 + scene.sonars.len());
    let mut add = |writer: &mut mcap::Writer<BufWriter<File>>,
                   topic: String,
                   schema: &str,
                   meta: BTreeMap<String, String>| {
        let schema_id = schema_ids.get(schema).copied().unwrap_or(0);
        let id = writer.add_channel(schema_id, &topic, sch::MESSAGE_ENCODING, &meta)?;
        chans.push(Chan { id, topic, last_time: None, sequence: 0, count: 0 });
        Ok::<_, RecordError>(())
    };
    add(writer, TOPIC_WORLD.into(), sch::SCENE_UPDATE, BTreeMap::new())?;
    add(writer, TOPIC_TF.into(), sch::FRAME_TRANSFORM, BTreeMap::new())?;
    add(writer, TOPIC_PATH.into(), sch::SCENE_UPDATE, BTreeMap::new())?;
    add(writer, TOPIC_EVENTS.into(), sch::LOG, BTreeMap::new())?;
    add(writer, TOPIC_AGENT.into(), sch::AGENT_STEP, BTreeMap::new())?;
    add(writer, TOPIC_METRICS.into(), sch::WINDOW_METRICS, BTreeMap::new())?;
    for (i, s) in scene.sonars.iter().enumerate() {
        let meta = BTreeMap::from([
            ("rays".to_owned(), s.rays.to_string()),
            ("beam_width_rad".to_owned(), s.beam_width_rad.to_string()),
            ("max_range_m".to_owned(), s.max_range_m.to_string()),
        ]);
        add(writer, sonar_topic(i), sch::LASER_SCAN, meta)?;
    }

    writer.write_metadata(&Metadata {
        name: "sonarq".into(),
        metadata: BTreeMap::from([
            ("world".to_owned(), scene.world_name.clone()),
            ("actions_per_second".to_owned(), config.actions_per_second.to_string()),
            ("every".to_owned(), config.every.to_string()),
            ("sonars".to_owned(), scene.sonars.len().to_string()),
            ("time".to_owned(), "simulated: step s at (s + 1) / actions_per_second seconds".to_owned()),
            ("writer".to_owned(), concat!("sonarq-record ", env!("CARGO_PKG_VERSION")).to_owned()),
        ]),
    })?;
    Ok(chans)
}

/// Each sonar's frame, mount and slice of `StepRecord::ray_ranges`; and the total ray count.
fn sonar_layouts(scene: &SceneInfo) -> (Vec<SonarLayout>, usize) {
    let mut offset = 0;
    let sonars = scene
        .sonars
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let layout = SonarLayout {
                frame: sonar_frame(i),
                offset,
                rays: s.rays,
                half_beam: 0.5 * s.beam_width_rad,
                x: s.x,
                y: s.y,
                heading: s.heading_rad,
            };
            offset += s.rays;
            layout
        })
        .collect();
    (sonars, offset)
}

fn encode<T: Serialize>(scratch: &mut Vec<u8>, msg: &T) -> Result<()> {
    scratch.clear();
    serde_json::to_writer(scratch, msg)?;
    Ok(())
}

fn quantized_yaw(theta: f64) -> Quaternion {
    let q = Quaternion::yaw(theta);
    Quaternion { x: 0.0, y: 0.0, z: quantize(q.z, UNIT_STEPS), w: quantize(q.w, UNIT_STEPS) }
}

fn line(kind: u32, points: Vec<Vec3>, thickness: f64, color: Color) -> LinePrimitive {
    LinePrimitive {
        kind,
        pose: Pose::IDENTITY,
        thickness,
        scale_invariant: false,
        points,
        color,
        colors: Vec::new(),
        indices: Vec::new(),
    }
}

fn validate_scene(scene: &SceneInfo) -> Result<()> {
    let finite = |field: String, v: f64| {
        if v.is_finite() { Ok(()) } else { Err(RecordError::input(field, format!("{v} is not finite"))) }
    };
    for (i, seg) in scene.segments.iter().enumerate() {
        for (j, &v) in seg.iter().enumerate() {
            finite(format!("SceneInfo::segments[{i}][{j}]"), v)?;
        }
    }
    for (i, p) in scene.footprint.iter().enumerate() {
        for (j, &v) in p.iter().enumerate() {
            finite(format!("SceneInfo::footprint[{i}][{j}]"), v)?;
        }
    }
    for (i, s) in scene.sonars.iter().enumerate() {
        finite(format!("SceneInfo::sonars[{i}].x"), s.x)?;
        finite(format!("SceneInfo::sonars[{i}].y"), s.y)?;
        finite(format!("SceneInfo::sonars[{i}].heading_rad"), s.heading_rad)?;
        finite(format!("SceneInfo::sonars[{i}].beam_width_rad"), s.beam_width_rad)?;
        finite(format!("SceneInfo::sonars[{i}].max_range_m"), s.max_range_m)?;
        if s.rays == 0 {
            return Err(RecordError::input(format!("SceneInfo::sonars[{i}].rays"), "must be at least 1"));
        }
        if s.beam_width_rad < 0.0 {
            return Err(RecordError::input(
                format!("SceneInfo::sonars[{i}].beam_width_rad"),
                format!("{} is negative", s.beam_width_rad),
            ));
        }
    }
    Ok(())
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

    #[test]
    fn quantize_keeps_exact_and_huge_values_sane() {
        assert_eq!(quantize(1.234_567_89, 1e4), 1.2346);
        assert_eq!(quantize(1.234_567_89, 1e4).to_string(), "1.2346", "prints short");
        assert_eq!(quantize(-0.000_04, 1e4), 0.0);
        assert_eq!(quantize(1e300, 1e4), 1e300, "no overflow to infinity");
    }
}
