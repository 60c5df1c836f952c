//! sonarq-record writes a training run's log and figures from plain data: `run.mcap` (an MCAP
//! file with Foxglove's schemas, opened by Foxglove as it is), `trajectory.png` and
//! `learning.png`. It knows neither the simulator nor the agent; the caller copies their state
//! into [`SceneInfo`], [`StepRecord`], [`Event`], [`WindowMetrics`], [`TrajectoryPlot`] and
//! [`LearningPoint`]. The only sonarq dependency is the leaf `sonarq-io`, for atomic file writes.
//!
//! # Modules
//!
//! - [`mcap_writer`] (`mcap_writer.rs`): [`Recorder`], [`RecordConfig`], [`RecordStats`]; the
//!   topics, the simulated log time and crash safety are described there.
//! - [`schemas`] (`schemas.rs`): the JSON schemas (Foxglove's `foxglove.FrameTransform`,
//!   `foxglove.LaserScan`, `foxglove.SceneUpdate`, `foxglove.Log`; sonarq's `sonarq.AgentStep`,
//!   `sonarq.WindowMetrics`) and the message shapes written with them.
//! - [`plots`] (`plots.rs`): [`plot_trajectory`] and [`plot_learning`], bitmap PNGs with a bundled
//!   font.
//! - [`input`] (`input.rs`): the plain-data inputs.
//! - [`error`] (`error.rs`): [`RecordError`].
//!
//! See `README.md` for opening a run in Foxglove.

pub mod error;
pub mod input;
pub mod mcap_writer;
pub mod plots;
pub mod schemas;

pub use error::{RecordError, Result};
pub use input::{Event, EventKind, SceneInfo, SonarInfo, StepRecord, WindowMetrics};
pub use mcap_writer::{
    Compression, DEFAULT_ACTIONS_PER_SECOND, DEFAULT_CHUNK_BYTES, RecordConfig, RecordStats, Recorder,
};
pub use plots::{
    LearningPoint, TrajectoryLayout, TrajectoryPlot, path_colour, plot_learning, plot_trajectory,
};

/// The README's examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
