//! The live view: the log's topics over the Foxglove WebSocket protocol while a run goes on, so
//! that Foxglove (**Open connection** → `ws://127.0.0.1:8765`) shows the robot learning.
//!
//! - [`config`]: [`LiveConfig`] (`[live]`: `enabled`, `address`, `port`, `rate`), [`LiveAddress`] and
//!   [`LiveRate`].
//! - [`throttle`]: [`Throttle`], which holds a watched run to its rate and picks the published
//!   steps (at most [`MAX_PUBLISH_HZ`] a second).
//! - `view` (feature `websocket`): `LiveView`, the message builder ([`crate::Topics`])
//!   publishing to the Foxglove SDK's WebSocket server through `ws_sink`, whose `latch`
//!   re-sends the scene, the sonar mounts, the latest path and metrics row to a viewer that connects later.
//!
//! The channels are exactly the file's: the same [`crate::ChannelSpec`]s (topics, schemas,
//! encodings, metadata) and messages, from the same code; a viewer sees the steps the throttle
//! picks, each with every topic, and the failures and recoveries of those steps.

pub mod config;
pub mod throttle;

#[cfg(feature = "websocket")]
mod latch;
#[cfg(feature = "websocket")]
mod view;
#[cfg(feature = "websocket")]
mod ws_sink;

pub use config::{
    DEFAULT_LIVE_ADDRESS, DEFAULT_LIVE_PORT, LiveAddress, LiveConfig, LiveRate, MAX_PUBLISH_HZ,
};
pub use throttle::Throttle;
#[cfg(feature = "websocket")]
pub use view::LiveView;
