//! The message builder: every topic of the log, built from plain data and published to any
//! [`Sink`] — the MCAP file ([`crate::McapSink`]) or the live Foxglove view (the `live` module).
//!
//! # Topics
//!
//! | topic | schema (encoding) | when |
//! |---|---|---|
//! | `/world` | `foxglove.SceneUpdate` (protobuf) | once at t = 0: walls (`CubePrimitive`s, frame `world`), robot outline (`LINE_LOOP`, frame `robot`) |
//! | `/tf` | `foxglove.FrameTransform` (protobuf) | `world → robot` every recorded step and after every recovery move; `robot → sonar_i` at t = 0 and again with each path update |
//! | `/sonar/<i>` | `foxglove.LaserScan` (protobuf) | every recorded step, frame `sonar_<i>`, the cone's rays from −beam/2 to +beam/2; NaN for a ray with no echo |
//! | `/sonar/cones` | `foxglove.SceneUpdate` (protobuf) | every recorded step: entity `cone_<i>` in frame `sonar_<i>`, a translucent triangle fan to the nearest echo (grey to the maximum range when there is none) |
//! | `/robot/path` | `foxglove.SceneUpdate` (protobuf) | every [`RecordConfig::path_every`] recorded steps and at finish: the last [`RecordConfig::path_points`] positions (`LINE_STRIP`) |
//! | `/events` | `foxglove.Log` (protobuf) | every event: failures (WARNING), recoveries (INFO), external resets (ERROR), goals reached (INFO), timed out (WARNING), abandoned (INFO) |
//! | `/agent` | `sonarq.AgentStep` (JSON) | every recorded step: step, cluster, action, TD error, Q row, reward, readings, coded input |
//! | `/metrics` | `sonarq.WindowMetrics` (JSON) | every window: the caller's row, schema derived from the first row |
//! | `/map` | `foxglove.Grid` (protobuf) | every window of a run that maps: the occupancy map (frame `world`, field `occupancy`, ROS values); declared with the first |
//! | `/movers` | `foxglove.SceneUpdate` (protobuf) | every recorded step of a scene with movers: entity `movers` in frame `world`, a cylinder per circle and a cube per box at its centre |
//! | `/goal` | `foxglove.SceneUpdate` (protobuf) | every new goal of the goal task: entity `goal` in frame `world`, a green disc of the reach radius; declared with the first |
//! | `/robots` | `foxglove.SceneUpdate` (protobuf) | a run of several robots, once: entity `robot_<i>` per other robot, its outline locked to frame `robot_<i>` (which `/tf` moves every recorded step); declared with the first |
//!
//! The Foxglove messages are the SDK's own types (`foxglove::messages`), with the schemas
//! (`FileDescriptorSet`s) and message encoding the SDK gives. Time: see [`crate::time`].
//!
//! Standing messages — the scene on `/world`, each sonar mount on `/tf`, the latest
//! `/robot/path`, the latest `/metrics` row — are marked with [`OutMessage::latch`](crate::OutMessage::latch), so that a live
//! sink can re-send them to a viewer that connects later.

mod agent;
mod channels;
mod events;
mod geometry;
mod goal;
mod grid;
mod json;
mod metrics;
mod movers;
mod robots;
mod sonars;
mod world;

use std::collections::{BTreeMap, VecDeque};

use foxglove::Encode;
use foxglove::messages::{FrameTransform, Grid, LaserScan, Log, Quaternion, SceneUpdate, Vector3};
use serde::Serialize;

pub use agent::{AGENT_STEP, agent_step_schema};
pub use channels::{JSON_ENCODING, JSON_SCHEMA_ENCODING};
pub use metrics::WINDOW_METRICS;
pub use robots::robot_frame;
pub use sonars::sonar_frame;
pub use world::{FRAME_ROBOT, FRAME_WORLD};

use crate::config::RecordConfig;
use crate::error::{RecordError, Result};
use crate::input::{Event, GoalMarker, MapGrid, MoverOutline, SceneInfo, StepRecord};
use crate::sink::{ChannelId, Sink};
use crate::stats::RecordStats;
use crate::time::SimClock;
use channels::{Channels, json_spec, protobuf_spec};
use geometry::{LENGTH_STEPS_PER_M, quantize, quantized_yaw, timestamp, vector, yaw};
use json::encode_json;
use sonars::SonarLayout;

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
/// Topic of the sonar cones.
pub const TOPIC_CONES: &str = "/sonar/cones";
/// Topic of the occupancy map a run builds.
pub const TOPIC_MAP: &str = "/map";
/// Topic of the moving obstacles (declared only when the scene has some).
pub const TOPIC_MOVERS: &str = "/movers";
/// Topic of the other robots of a run of several (declared with the first).
pub const TOPIC_ROBOTS: &str = "/robots";
/// The goal task's current goal.
pub const TOPIC_GOAL: &str = "/goal";

/// Topic of sonar `i`'s scans: `/sonar/<i>`.
pub fn sonar_topic(i: usize) -> String {
    format!("/sonar/{i}")
}

/// The channels, by job.
#[derive(Debug, Clone, Copy)]
struct Ids {
    tf: ChannelId,
    path: ChannelId,
    events: ChannelId,
    agent: ChannelId,
    cones: ChannelId,
    /// Sonar `i` is `sonar0 + i`.
    sonar0: u16,
    metrics: ChannelId,
    /// Declared with the first map (a run that does not map has no `/map`).
    map: ChannelId,
    /// `/movers`, when the scene has movers.
    movers: Option<ChannelId>,
    /// Declared with the first goal (a run without the goal task has no `/goal`).
    goal: ChannelId,
    /// Declared with the first other robots' poses (a run of one robot has no `/robots`).
    robots: ChannelId,
}

/// Builds every message of the log and hands it to a [`Sink`]. See the [module docs](self).
#[derive(Debug)]
pub struct Topics {
    config: RecordConfig,
    clock: SimClock,
    channels: Channels,
    ids: Ids,
    sonars: Vec<SonarLayout>,
    total_rays: usize,
    path: VecDeque<[f64; 2]>,
    path_dirty: bool,
    recorded_steps: u64,
    last_pose_time: u64,
    metrics_fields: Option<Vec<String>>,
    buf: Vec<u8>,
    readings: Vec<f64>,
    mover_outlines: Vec<MoverOutline>,
    footprint: Vec<[f64; 2]>,
    /// How many other robots `/robots` drew (0 until the first [`Topics::robots`]).
    other_robots: usize,
}

impl Topics {
    /// Checks `config` and `scene`, declares every channel to `sink` (but `/metrics`, whose
    /// schema comes with the first row) and publishes the scene and the sonar mounts at t = 0.
    pub fn start<S: Sink + ?Sized>(config: &RecordConfig, scene: &SceneInfo, sink: &mut S) -> Result<Self> {
        config.validate()?;
        validate_scene(scene)?;
        let (sonars, total_rays) = sonars::layouts(scene);
        let mut channels = Channels::default();
        let none = BTreeMap::new;
        let world = channels.push(protobuf_spec::<SceneUpdate>(TOPIC_WORLD.into(), none()));
        let tf = channels.push(protobuf_spec::<FrameTransform>(TOPIC_TF.into(), none()));
        let path = channels.push(protobuf_spec::<SceneUpdate>(TOPIC_PATH.into(), none()));
        let events = channels.push(protobuf_spec::<Log>(TOPIC_EVENTS.into(), none()));
        let agent = channels.push(json_spec(TOPIC_AGENT, AGENT_STEP, &agent_step_schema()));
        let cones = channels.push(protobuf_spec::<SceneUpdate>(TOPIC_CONES.into(), none()));
        let sonar0 = channels.next_id().0;
        for (i, s) in scene.sonars.iter().enumerate() {
            let meta = BTreeMap::from([
                ("rays".to_owned(), s.rays.to_string()),
                ("beam_width_rad".to_owned(), s.beam_width_rad.to_string()),
                ("max_range_m".to_owned(), s.max_range_m.to_string()),
                ("no_echo".to_owned(), "NaN".to_owned()),
            ]);
            channels.push(protobuf_spec::<LaserScan>(sonar_topic(i), meta));
        }
        // Described properly once the first row shows its fields.
        let metrics = channels.push(json_spec(TOPIC_METRICS, WINDOW_METRICS, &serde_json::Value::Null));
        let map = channels.push(protobuf_spec::<Grid>(TOPIC_MAP.into(), none()));
        let movers = (!scene.movers.is_empty())
            .then(|| channels.push(protobuf_spec::<SceneUpdate>(TOPIC_MOVERS.into(), none())));
        let goal = channels.push(protobuf_spec::<SceneUpdate>(TOPIC_GOAL.into(), none()));
        let robots = channels.push(protobuf_spec::<SceneUpdate>(TOPIC_ROBOTS.into(), none()));
        let ids = Ids { tf, path, events, agent, cones, sonar0, metrics, map, movers, goal, robots };
        for id in (0..metrics.0).map(ChannelId).chain(movers) {
            channels.declare(id, sink)?;
        }

        let mut topics = Self {
            config: config.clone(),
            clock: SimClock::new(config.step_ns()),
            channels,
            ids,
            sonars,
            total_rays,
            path: VecDeque::with_capacity(if config.path_every > 0 { config.path_points } else { 0 }),
            path_dirty: false,
            recorded_steps: 0,
            last_pose_time: 0,
            metrics_fields: None,
            buf: Vec::with_capacity(4096),
            readings: Vec::new(),
            mover_outlines: scene.movers.clone(),
            footprint: scene.footprint.clone(),
            other_robots: 0,
        };
        let t = topics.channels.stamp(world, 0);
        topics.publish_latched(sink, world, t, 0, &world::world_update(scene, t))?;
        topics.publish_mounts(sink, 0)?;
        Ok(topics)
    }

    /// The configuration the builder runs with.
    pub fn config(&self) -> &RecordConfig {
        &self.config
    }

    /// The log's simulated clock.
    pub fn clock(&self) -> SimClock {
        self.clock
    }

    /// Offers one policy step; returns whether it was recorded (see [`RecordConfig::every`]).
    ///
    /// Call it for every step: unrecorded steps still extend `/robot/path`. Of a step that is
    /// not recorded only `step` and `pose` are read, so its slices may be empty. A non-finite
    /// pose, a NaN, −∞ or negative ray range, or a `ray_ranges` whose length is not the scene's
    /// total ray count, is an error and nothing of the step is written. Non-finite agent values,
    /// readings and coded inputs are written as `null`.
    pub fn step<S: Sink + ?Sized>(&mut self, sink: &mut S, rec: &StepRecord<'_>) -> Result<bool> {
        let record = self.config.records(rec.step);
        self.step_if(sink, rec, record)
    }

    /// [`Topics::step`] with the caller's choice of steps instead of [`RecordConfig::every`]:
    /// the step is published if `publish` (a live view publishes the steps its throttle picks).
    /// Returns `publish`; the path, the checks and the empty slices are as in `step`.
    pub fn step_if<S: Sink + ?Sized>(
        &mut self,
        sink: &mut S,
        rec: &StepRecord<'_>,
        publish: bool,
    ) -> Result<bool> {
        check_pose("StepRecord::pose", &rec.pose)?;
        self.extend_path(rec.pose);
        if !publish {
            return Ok(false);
        }
        self.check_rays(rec.ray_ranges)?;
        self.check_movers(rec.movers)?;

        let desired = self.clock.step_time_ns(rec.step);
        self.publish_robot(sink, desired, rec.pose)?;
        let cones = self.ids.cones;
        let t_cones = self.channels.stamp(cones, desired);
        let mut entities = Vec::with_capacity(self.sonars.len());
        for (i, s) in self.sonars.iter().enumerate() {
            let rays = s.rays_of(rec.ray_ranges);
            let id = ChannelId(self.ids.sonar0.saturating_add(i as u16));
            let t = self.channels.stamp(id, desired);
            publish_to(&mut self.channels, &mut self.buf, sink, (id, t, None), &s.scan(rays, t))?;
            entities.push(s.cone(rays, t_cones));
        }
        self.publish(sink, cones, t_cones, &SceneUpdate { deletions: Vec::new(), entities })?;
        if let Some(id) = self.ids.movers {
            let t = self.channels.stamp(id, desired);
            self.publish(sink, id, t, &movers::movers_update(&self.mover_outlines, rec.movers, t))?;
        }

        let agent = self.ids.agent;
        let t = self.channels.stamp(agent, desired);
        encode_json(&mut self.buf, &agent::AgentStep::new(rec, t, &mut self.readings))?;
        self.channels.write(sink, agent, t, &self.buf, None)?;

        self.recorded_steps += 1;
        if self.config.path_every > 0 && self.recorded_steps.is_multiple_of(self.config.path_every) {
            self.publish_path(sink, desired)?;
        }
        Ok(true)
    }

    /// Logs the robot's pose after each recovery move that followed step `step` (`poses[k]`:
    /// `[x, y, theta]` after move `k`) on `/tf`, at sub-step times between step `step` and the
    /// next, and adds them to the path. Recorded whatever [`RecordConfig::every`] is. A
    /// non-finite value is an error and none of the poses is written.
    pub fn recovery<S: Sink + ?Sized>(&mut self, sink: &mut S, step: u64, poses: &[[f64; 3]]) -> Result<()> {
        self.recovery_if(sink, step, poses, true)
    }

    /// [`Topics::recovery`] with the caller's choice: the poses are published if `publish`, and
    /// extend the path either way (a live view publishes the recoveries of the steps it shows).
    pub fn recovery_if<S: Sink + ?Sized>(
        &mut self,
        sink: &mut S,
        step: u64,
        poses: &[[f64; 3]],
        publish: bool,
    ) -> Result<()> {
        for (k, pose) in poses.iter().enumerate() {
            check_pose(&format!("recovery poses[{k}]"), pose)?;
        }
        for (k, &pose) in poses.iter().enumerate() {
            self.extend_path(pose);
            if publish {
                self.publish_robot(sink, self.clock.recovery_time_ns(step, k, poses.len()), pose)?;
            }
        }
        Ok(())
    }

    /// Logs an event on `/events` (whatever [`RecordConfig::every`] is).
    pub fn event<S: Sink + ?Sized>(&mut self, sink: &mut S, event: &Event) -> Result<()> {
        let id = self.ids.events;
        let t = self.channels.stamp(id, self.clock.step_time_ns(event.step));
        self.publish(sink, id, t, &events::event_log(event, t))
    }

    /// Logs one window's figures on `/metrics` at the time of `last_step`, the window's last
    /// policy step. `row` must serialise to a JSON object without a `timestamp` field, with the
    /// same fields every time; the channel's schema is derived from the first row.
    pub fn metrics<S: Sink + ?Sized>(
        &mut self,
        sink: &mut S,
        last_step: u64,
        row: &impl Serialize,
    ) -> Result<()> {
        let fields = metrics::row_object(row)?;
        let id = self.ids.metrics;
        if let Some(first) = &self.metrics_fields {
            metrics::check_same_fields(first, &fields)?;
        } else {
            let spec = json_spec(TOPIC_METRICS, WINDOW_METRICS, &metrics::metrics_schema(&fields));
            self.channels.respecify(id, spec);
            self.channels.declare(id, sink)?;
            self.metrics_fields = Some(fields.keys().cloned().collect());
        }
        let t = self.channels.stamp(id, self.clock.step_time_ns(last_step));
        encode_json(
            &mut self.buf,
            &metrics::TimedRow { timestamp: json::JsonTime::from_ns(t), fields: &fields },
        )?;
        // The latest row stands: a live viewer that subscribes later (or only once this first
        // row declared the channel) gets it at once.
        self.channels.write(sink, id, t, &self.buf, Some(0))
    }

    /// Logs the occupancy map on `/map` at the time of `last_step` (declaring the channel with
    /// the first map); the latest map stands for a live viewer that connects later.
    pub fn map<S: Sink + ?Sized>(&mut self, sink: &mut S, last_step: u64, map: &MapGrid<'_>) -> Result<()> {
        grid::validate(map)?;
        let id = self.ids.map;
        self.channels.declare(id, sink)?;
        let t = self.channels.stamp(id, self.clock.step_time_ns(last_step));
        self.publish_latched(sink, id, t, 0, &grid::grid_message(map, t))
    }

    /// Logs the goal task's current goal on `/goal` at the time of `step` (declaring the channel
    /// with the first goal); the latest goal stands for a live viewer that connects later.
    pub fn goal<S: Sink + ?Sized>(&mut self, sink: &mut S, step: u64, goal: &GoalMarker) -> Result<()> {
        goal::validate(goal)?;
        let id = self.ids.goal;
        self.channels.declare(id, sink)?;
        let t = self.channels.stamp(id, self.clock.step_time_ns(step));
        self.publish_latched(sink, id, t, 0, &goal::goal_update(goal, t))
    }

    /// Logs where the other robots of a run of several are after step `step` (`poses[k]`:
    /// `[x, y, theta]` of robot `k + 1`) as `world → robot_<k+1>` on `/tf`, if the step is
    /// recorded ([`RecordConfig::every`]); the first call declares `/robots` and draws their
    /// outlines, and the robot count may not change after it. A non-finite value is an error
    /// and nothing is written.
    pub fn robots<S: Sink + ?Sized>(&mut self, sink: &mut S, step: u64, poses: &[[f64; 3]]) -> Result<()> {
        for (k, pose) in poses.iter().enumerate() {
            check_pose(&format!("robot poses[{k}]"), pose)?;
        }
        if self.other_robots != 0 && poses.len() != self.other_robots {
            return Err(RecordError::input(
                "robot poses",
                format!("has {} robots, the log drew {}", poses.len(), self.other_robots),
            ));
        }
        if !self.config.records(step) || poses.is_empty() {
            return Ok(());
        }
        let desired = self.clock.step_time_ns(step);
        if self.other_robots == 0 {
            let id = self.ids.robots;
            self.channels.declare(id, sink)?;
            let t = self.channels.stamp(id, desired);
            self.publish_latched(sink, id, t, 0, &robots::robots_update(&self.footprint, poses.len(), t))?;
            self.other_robots = poses.len();
        }
        for (k, &pose) in poses.iter().enumerate() {
            self.publish_frame(sink, desired, &robot_frame(k + 1), pose)?;
        }
        Ok(())
    }

    /// Publishes the path if it changed since it was last sent: call once at the end.
    pub fn finish<S: Sink + ?Sized>(&mut self, sink: &mut S) -> Result<()> {
        if self.path_dirty && self.path.len() >= 2 {
            self.publish_path(sink, self.last_pose_time)?;
        }
        Ok(())
    }

    /// Messages per topic, messages and recorded steps so far (`chunks` and `bytes` are the
    /// sink's business and stay 0 here).
    pub fn counts(&self) -> RecordStats {
        let messages_per_topic = self.channels.counts();
        RecordStats {
            messages: messages_per_topic.values().sum(),
            messages_per_topic,
            recorded_steps: self.recorded_steps,
            chunks: 0,
            bytes: 0,
        }
    }

    fn publish<M, S>(&mut self, sink: &mut S, id: ChannelId, t: u64, msg: &M) -> Result<()>
    where
        M: Encode<Error = prost::EncodeError>,
        S: Sink + ?Sized,
    {
        publish_to(&mut self.channels, &mut self.buf, sink, (id, t, None), msg)
    }

    /// [`Self::publish`] of a standing message in latch slot `slot` (see [`OutMessage::latch`](crate::OutMessage::latch)).
    fn publish_latched<M, S>(&mut self, sink: &mut S, id: ChannelId, t: u64, slot: u16, msg: &M) -> Result<()>
    where
        M: Encode<Error = prost::EncodeError>,
        S: Sink + ?Sized,
    {
        publish_to(&mut self.channels, &mut self.buf, sink, (id, t, Some(slot)), msg)
    }

    fn extend_path(&mut self, pose: [f64; 3]) {
        if self.config.path_every > 0 {
            if self.path.len() == self.config.path_points {
                self.path.pop_front();
            }
            self.path.push_back([pose[0], pose[1]]);
            self.path_dirty = true;
        }
    }

    /// `world → robot` at (about) `desired`.
    fn publish_robot<S: Sink + ?Sized>(&mut self, sink: &mut S, desired: u64, pose: [f64; 3]) -> Result<()> {
        let t = self.publish_frame(sink, desired, FRAME_ROBOT, pose)?;
        self.last_pose_time = self.last_pose_time.max(t);
        Ok(())
    }

    /// `world → frame` at `pose` (position stored to the log's length step, yaw quantized), at
    /// (about) `desired`; the time it was stamped with.
    fn publish_frame<S: Sink + ?Sized>(
        &mut self,
        sink: &mut S,
        desired: u64,
        frame: &str,
        pose: [f64; 3],
    ) -> Result<u64> {
        let tf = self.ids.tf;
        let t = self.channels.stamp(tf, desired);
        let [x, y, theta] = pose;
        let translation = vector(quantize(x, LENGTH_STEPS_PER_M), quantize(y, LENGTH_STEPS_PER_M), 0.0);
        self.publish(sink, tf, t, &transform(FRAME_WORLD, frame, t, translation, quantized_yaw(theta)))?;
        Ok(t)
    }

    /// `robot → sonar_i` for every sonar, at `desired` (1 ns apart on `/tf`).
    fn publish_mounts<S: Sink + ?Sized>(&mut self, sink: &mut S, desired: u64) -> Result<()> {
        let tf = self.ids.tf;
        for (slot, s) in self.sonars.iter().enumerate() {
            let t = self.channels.stamp(tf, desired);
            let [x, y, heading] = s.mount;
            let msg = transform(FRAME_ROBOT, &s.frame, t, vector(x, y, 0.0), yaw(heading));
            // At most u16::MAX - 16 sonars (`validate_scene`): the slot fits.
            let latch = Some(u16::try_from(slot).unwrap_or(u16::MAX));
            publish_to(&mut self.channels, &mut self.buf, sink, (tf, t, latch), &msg)?;
        }
        Ok(())
    }

    fn publish_path<S: Sink + ?Sized>(&mut self, sink: &mut S, desired: u64) -> Result<()> {
        let id = self.ids.path;
        let t = self.channels.stamp(id, desired);
        self.publish_latched(sink, id, t, 0, &world::path_update(&self.path, t))?;
        self.path_dirty = false;
        // Re-send the sensor mounts: a viewer that starts mid-file then still has them.
        self.publish_mounts(sink, desired)
    }

    fn check_movers(&self, centres: &[[f64; 2]]) -> Result<()> {
        if centres.len() != self.mover_outlines.len() {
            return Err(RecordError::input(
                "StepRecord::movers",
                format!("has {} centres, the scene has {} movers", centres.len(), self.mover_outlines.len()),
            ));
        }
        match centres.iter().flatten().find(|v| !v.is_finite()) {
            Some(v) => Err(RecordError::input("StepRecord::movers", format!("{v} is not finite"))),
            None => Ok(()),
        }
    }

    fn check_rays(&self, rays: &[f64]) -> Result<()> {
        if rays.len() != self.total_rays {
            return Err(RecordError::input(
                "StepRecord::ray_ranges",
                format!("has {} values, the scene's sonars have {} rays", rays.len(), self.total_rays),
            ));
        }
        if let Some((i, r)) = rays.iter().enumerate().find(|&(_, &r)| r.is_nan() || r < 0.0) {
            return Err(RecordError::input(
                format!("StepRecord::ray_ranges[{i}]"),
                format!("{r} is not a range (no echo is +inf)"),
            ));
        }
        Ok(())
    }
}

/// Encodes `msg` into `buf` and writes it on `id` at `t` in latch slot `latch` (`at`).
fn publish_to<M, S>(
    channels: &mut Channels,
    buf: &mut Vec<u8>,
    sink: &mut S,
    (id, t, latch): (ChannelId, u64, Option<u16>),
    msg: &M,
) -> Result<()>
where
    M: Encode<Error = prost::EncodeError>,
    S: Sink + ?Sized,
{
    buf.clear();
    msg.encode(buf)?;
    channels.write(sink, id, t, buf, latch)
}

fn transform(
    parent: &str,
    child: &str,
    t: u64,
    translation: Vector3,
    rotation: Quaternion,
) -> FrameTransform {
    FrameTransform {
        timestamp: Some(timestamp(t)),
        parent_frame_id: parent.to_owned(),
        child_frame_id: child.to_owned(),
        translation: Some(translation),
        rotation: Some(rotation),
    }
}

fn check_pose(what: &str, pose: &[f64; 3]) -> Result<()> {
    match pose.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(RecordError::input(format!("{what}[{i}]"), format!("{} is not finite", pose[i]))),
        None => Ok(()),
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
    if scene.sonars.len() > usize::from(u16::MAX) - 16 {
        return Err(RecordError::input(
            "SceneInfo::sonars",
            format!("{} sonars is too many", scene.sonars.len()),
        ));
    }
    Ok(())
}
