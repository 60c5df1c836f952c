//! [`LiveView`]: one run's live view — the message builder ([`Topics`]) publishing to a Foxglove
//! WebSocket server ([`WsSink`]), held to its rate by a [`Throttle`].

use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use foxglove::{Context, FoxgloveError, WebSocketServer, WebSocketServerHandle};
use serde::Serialize;

use super::config::LiveConfig;
use super::latch::Latch;
use super::throttle::Throttle;
use super::ws_sink::WsSink;
use crate::config::RecordConfig;
use crate::error::{RecordError, Result};
use crate::input::{Event, GoalMarker, MapGrid, SceneInfo, StepRecord};
use crate::stats::RecordStats;
use crate::topics::Topics;

/// How long stopping waits for the server's tasks (closing each viewer's connection).
const STOP_TIMEOUT: Duration = Duration::from_secs(2);
/// How long [`LiveView::finish`] lets the last messages (the final path) reach connected viewers:
/// stopping drops what the server still has queued.
const LINGER: Duration = Duration::from_millis(200);

/// Serves one run's topics over the Foxglove WebSocket protocol while it goes on: the same
/// channels, schemas and messages as `run.mcap`, for the steps the [`Throttle`] picks. No step
/// is built while no viewer is connected. Dropping it (or [`LiveView::finish`]) stops the
/// server and closes every connection.
///
/// The caller drives it like a [`crate::Recorder`], and per step first calls
/// [`LiveView::pace`] (which sleeps to keep the rate) and [`LiveView::wants`] (whether to hand
/// over the step's rays, readings and inputs).
///
/// # Example
/// ```
/// use std::sync::atomic::AtomicBool;
/// use sonarq_record::live::{LiveConfig, LiveRate, LiveView};
/// use sonarq_record::{RecordConfig, SceneInfo, SonarInfo, StepRecord};
///
/// let scene = SceneInfo {
///     world_name: "box".into(),
///     segments: vec![[0.0, 0.0, 4.0, 0.0], [4.0, 0.0, 4.0, 4.0]],
///     footprint: vec![[0.2, 0.2], [-0.2, 0.2], [-0.2, -0.2], [0.2, -0.2]],
///     sonars: vec![SonarInfo { x: 0.2, y: 0.0, heading_rad: 0.0, beam_width_rad: 0.26, rays: 1, max_range_m: 5.0 }],
///     movers: Vec::new(),
/// };
/// let config = LiveConfig { enabled: true, port: 0, rate: LiveRate::Max, ..LiveConfig::default() };
/// let mut live = LiveView::start(&config, &RecordConfig::default(), &scene)?;
/// assert!(live.url().starts_with("ws://127.0.0.1:"));
/// let stop = AtomicBool::new(false);
/// for step in 0..3 {
///     live.pace(step, &stop);
///     let publish = live.wants(step); // false: nobody is watching
///     live.step(&StepRecord {
///         step, pose: [1.0, 1.0, 0.0], ray_ranges: &[2.0], readings_m: &[2.0], x: &[0.5],
///         cluster: 0, action: 0, td_error: None, q_row: &[0.0], reward: 0.0, movers: &[],
///     }, publish)?;
/// }
/// let stats = live.finish()?;
/// assert_eq!(stats.messages_per_topic["/world"], 1, "the scene, sent at start");
/// # Ok::<(), sonarq_record::RecordError>(())
/// ```
pub struct LiveView {
    topics: Topics,
    sink: WsSink,
    throttle: Throttle,
    /// The last step published: its failure's recovery and events go out with it.
    last_published: Option<u64>,
    url: String,
    port: u16,
    server: Option<WebSocketServerHandle>,
    runtime: Option<tokio::runtime::Runtime>,
}

impl std::fmt::Debug for LiveView {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LiveView")
            .field("url", &self.url)
            .field("throttle", &self.throttle)
            .finish_non_exhaustive()
    }
}

impl LiveView {
    /// A live view for `config`, or `None` when it is off (`enabled = false`).
    pub fn start_if_enabled(
        config: &LiveConfig,
        record: &RecordConfig,
        scene: &SceneInfo,
    ) -> Result<Option<Self>> {
        config.validate()?;
        if config.enabled { Self::start(config, record, scene).map(Some) } else { Ok(None) }
    }

    /// Starts the server on `config.address` and `config.port` (whatever `config.enabled` says)
    /// and publishes the scene; `record` gives the log's clock and path (not its `every`).
    ///
    /// A port that is taken is [`RecordError::LiveBind`], naming the address and port.
    pub fn start(config: &LiveConfig, record: &RecordConfig, scene: &SceneInfo) -> Result<Self> {
        config.validate()?;
        record.validate()?;
        // One worker thread: the server only forwards queued messages.
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(1)
            .thread_name("sonarq-live")
            .enable_all()
            .build()
            .map_err(RecordError::LiveRuntime)?;
        let context = Context::new();
        let latch = Arc::new(Latch::default());
        let server = WebSocketServer::new()
            .name("sonarq")
            .bind(config.bind_host(), config.port)
            .context(&context)
            .listener(Arc::clone(&latch) as Arc<dyn foxglove::websocket::ServerListener>);
        let handle = runtime.block_on(server.start()).map_err(|e| match e {
            FoxgloveError::Bind(source) => {
                RecordError::LiveBind { address: config.host_port(config.port), source }
            }
            other => RecordError::Live(other),
        })?;
        let port = handle.port();
        let mut sink = WsSink::new(context, latch);
        let topics = Topics::start(record, scene, &mut sink)?;
        Ok(Self {
            topics,
            sink,
            throttle: Throttle::new(config.rate, record.actions_per_second),
            last_published: None,
            url: format!("ws://{}", config.host_port(port)),
            port,
            server: Some(handle),
            runtime: Some(runtime),
        })
    }

    /// The URL to open in Foxglove, e.g. `ws://127.0.0.1:8765`.
    pub fn url(&self) -> &str {
        &self.url
    }

    /// The port listened on (the one picked when the config said 0).
    pub fn port(&self) -> u16 {
        self.port
    }

    /// Viewers connected now.
    pub fn viewers(&self) -> usize {
        self.server.as_ref().map_or(0, WebSocketServerHandle::client_count)
    }

    /// Waits until policy step `step` is due at the configured rate; returns early once `stop`
    /// is set (see [`Throttle::pace`]).
    pub fn pace(&mut self, step: u64, stop: &AtomicBool) {
        self.throttle.pace(step, stop);
    }

    /// Whether policy step `step` is published: the throttle picks it and a viewer is connected.
    /// Ask before the step, so that the caller collects its readings only when they are wanted.
    pub fn wants(&mut self, step: u64) -> bool {
        self.throttle.picks(step) && self.viewers() > 0
    }

    /// Offers one policy step (call it for every step: each extends `/robot/path`); published
    /// if `publish` (from [`LiveView::wants`]), and then read as [`Topics::step`] reads it.
    pub fn step(&mut self, rec: &StepRecord<'_>, publish: bool) -> Result<()> {
        self.topics.step_if(&mut self.sink, rec, publish)?;
        if publish {
            self.last_published = Some(rec.step);
        }
        Ok(())
    }

    /// The robot's pose after each recovery move that followed step `step`: published if that
    /// step was; the path takes them either way.
    pub fn recovery(&mut self, step: u64, poses: &[[f64; 3]]) -> Result<()> {
        let publish = self.last_published == Some(step);
        self.topics.recovery_if(&mut self.sink, step, poses, publish)
    }

    /// An event on `/events`, published if its step was.
    pub fn event(&mut self, event: &Event) -> Result<()> {
        if self.last_published == Some(event.step) {
            self.topics.event(&mut self.sink, event)?;
        }
        Ok(())
    }

    /// One window's figures on `/metrics` (see [`Topics::metrics`]), built even while no viewer
    /// is connected (a row a window costs nothing), so that the latest row stands for one that
    /// connects later; unpaced, at most 30 rows a second.
    pub fn metrics(&mut self, last_step: u64, row: &impl Serialize) -> Result<()> {
        if self.throttle.picks_row() {
            self.topics.metrics(&mut self.sink, last_step, row)?;
        }
        Ok(())
    }

    /// Publishes the occupancy map (every call: once per window, and it stands for late viewers).
    pub fn map(&mut self, last_step: u64, map: &MapGrid<'_>) -> Result<()> {
        self.topics.map(&mut self.sink, last_step, map)
    }

    /// The goal task's current goal on `/goal` (see [`Topics::goal`]), published whatever the
    /// pace (a goal changes at most once a step), standing for a viewer that connects later.
    pub fn goal(&mut self, step: u64, goal: &GoalMarker) -> Result<()> {
        self.topics.goal(&mut self.sink, step, goal)
    }

    /// Publishes the last path, gives it 200 ms to reach the viewers, stops the server (closing
    /// every connection) and returns what was published: messages per topic, and the steps
    /// published as `recorded_steps`.
    pub fn finish(mut self) -> Result<RecordStats> {
        let last_path = self.topics.finish(&mut self.sink);
        let stats = self.topics.counts();
        if self.viewers() > 0 {
            std::thread::sleep(LINGER);
        }
        self.stop();
        last_path.map(|()| stats)
    }

    /// Stops the server: its tasks close every connection (for at most [`STOP_TIMEOUT`]), then
    /// the runtime ends.
    fn stop(&mut self) {
        let (Some(server), Some(runtime)) = (self.server.take(), self.runtime.take()) else { return };
        let shutdown = server.stop();
        if tokio::runtime::Handle::try_current().is_ok() {
            // Called inside some other tokio runtime, which refuses blocking: end in the background.
            shutdown.detach_all();
            runtime.shutdown_background();
            return;
        }
        let _ = runtime.block_on(async { tokio::time::timeout(STOP_TIMEOUT, shutdown.wait()).await });
        runtime.shutdown_timeout(STOP_TIMEOUT);
    }
}

impl Drop for LiveView {
    /// Stops the server if [`LiveView::finish`] was not called.
    fn drop(&mut self) {
        self.stop();
    }
}
