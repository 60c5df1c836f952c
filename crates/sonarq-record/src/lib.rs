//! sonarq-record writes a training run's log and figures from plain data: `run.mcap` (an MCAP
//! file of Foxglove SDK messages, opened by Foxglove as it is), `trajectory.png` and
//! `learning.png`. It knows neither the simulator nor the agent; the caller copies their state
//! into [`SceneInfo`], [`StepRecord`], [`Event`], recovery poses, any serde row of window
//! figures, [`TrajectoryPlot`] and [`LearningPoint`]. The only sonarq dependency is the leaf
//! `sonarq-io`, for atomic file writes. The `websocket` feature adds the live view's server (the
//! Foxglove SDK's, on a tokio runtime of its own).
//!
//! # Modules
//!
//! - [`recorder`]: [`Recorder`], one run's `run.mcap` — [`Topics`] writing to an [`McapSink`].
//! - [`topics`]: the message builder, every topic and frame, sink-agnostic (the same code can
//!   feed a live Foxglove view).
//! - [`sink`]: the [`Sink`] trait, [`ChannelSpec`] and [`OutMessage`].
//! - [`live`]: the live view over the Foxglove WebSocket protocol — [`live::LiveConfig`],
//!   [`live::Throttle`] and, with the `websocket` feature, `live::LiveView`.
//! - [`mcap_sink`]: [`McapSink`], the MCAP file; crash safety is described there.
//! - [`time`]: [`SimClock`], the simulated log time.
//! - [`config`]: [`RecordConfig`]. [`stats`]: [`RecordStats`].
//! - [`plots`]: [`plot_trajectory`] and [`plot_learning`], bitmap PNGs with a bundled font.
//! - [`input`]: the plain-data inputs. [`error`]: [`RecordError`].
//!
//! See `README.md` for opening a run in Foxglove.

pub mod config;
pub mod error;
pub mod input;
pub mod live;
pub mod mcap_sink;
pub mod plots;
pub mod recorder;
pub mod sink;
pub mod stats;
pub mod time;
pub mod topics;

pub use config::{Compression, DEFAULT_ACTIONS_PER_SECOND, DEFAULT_CHUNK_BYTES, RecordConfig};
pub use error::{RecordError, Result};
pub use input::{Event, EventKind, GoalMarker, MapGrid, MoverOutline, SceneInfo, SonarInfo, StepRecord};
pub use mcap_sink::{McapSink, McapSummary};
pub use plots::{
    LearningPoint, TrajectoryLayout, TrajectoryPlot, path_colour, plot_learning, plot_trajectory,
};
pub use recorder::Recorder;
pub use sink::{ChannelId, ChannelSpec, OutMessage, Sink};
pub use stats::RecordStats;
pub use time::SimClock;
pub use topics::Topics;

/// The README's examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
