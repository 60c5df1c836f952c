//! Where encoded messages go: the [`Sink`] trait and the channel and message descriptions it
//! receives.
//!
//! The message builder ([`Topics`](crate::Topics)) declares its channels and publishes each
//! message through a `Sink`; the MCAP file ([`McapSink`](crate::McapSink)) is one
//! implementation, and the live Foxglove WebSocket view (`live::WsSink`, feature `websocket`)
//! another, publishing the same topics from the same code.

use std::collections::BTreeMap;

use crate::error::Result;

/// A channel's number, given by the message builder in declaration order (from 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct ChannelId(pub u16);

/// Everything a sink needs to declare one channel.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ChannelSpec {
    /// The builder's number for the channel; [`OutMessage::channel`] refers to it.
    pub id: ChannelId,
    /// Topic, e.g. `/sonar/0`.
    pub topic: String,
    /// Schema name, encoding (`protobuf` or `jsonschema`) and data (a serialised
    /// `FileDescriptorSet`, or JSON Schema text).
    pub schema: foxglove::Schema,
    /// Message encoding: `protobuf` or `json`.
    pub message_encoding: String,
    /// Channel metadata (e.g. a sonar's ray count).
    pub metadata: BTreeMap<String, String>,
}

/// One encoded message on a declared channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OutMessage<'a> {
    /// The channel, as declared with [`Sink::add_channel`].
    pub channel: ChannelId,
    /// The message's number on its channel, from 0.
    pub sequence: u32,
    /// Simulated log time, ns (strictly increasing per channel); also the message's `timestamp`.
    pub log_time_ns: u64,
    /// The encoded message.
    pub data: &'a [u8],
    /// `Some(slot)` for a standing message — the scene, a sensor mount, the latest path or metrics row — that
    /// stays current until the channel's next message with the same slot replaces it: a live
    /// sink re-sends a channel's standing messages to a viewer that subscribes later. `None` for
    /// a message of its moment (a pose, a scan). A file sink ignores it.
    pub latch: Option<u16>,
}

/// A destination for the log's channels and messages.
pub trait Sink {
    /// Declares a channel; called once per channel, before its first message.
    fn add_channel(&mut self, channel: &ChannelSpec) -> Result<()>;

    /// Takes one message on a declared channel.
    fn write(&mut self, message: &OutMessage<'_>) -> Result<()>;
}
