//! The channel table: each channel's description, declaration state, clock and count.

use std::collections::BTreeMap;

use foxglove::Encode;

use crate::error::{RecordError, Result};
use crate::sink::{ChannelId, ChannelSpec, OutMessage, Sink};
use crate::time::strictly_after;

/// Schema encoding of sonarq's own channels: JSON Schema.
pub const JSON_SCHEMA_ENCODING: &str = "jsonschema";
/// Message encoding of sonarq's own channels: JSON.
pub const JSON_ENCODING: &str = "json";

/// A channel whose messages are the SDK's protobuf type `M`, with the schema the SDK gives.
pub(crate) fn protobuf_spec<M: Encode>(topic: String, metadata: BTreeMap<String, String>) -> ChannelSpec {
    let schema = M::get_schema().unwrap_or_else(|| foxglove::Schema::new("", "", Vec::new()));
    ChannelSpec { id: ChannelId(0), topic, schema, message_encoding: M::get_message_encoding(), metadata }
}

/// A JSON channel with schema `name` described by the JSON Schema `schema`.
pub(crate) fn json_spec(topic: &str, name: &str, schema: &serde_json::Value) -> ChannelSpec {
    ChannelSpec {
        id: ChannelId(0),
        topic: topic.to_owned(),
        schema: foxglove::Schema::new(name, JSON_SCHEMA_ENCODING, schema.to_string().into_bytes()),
        message_encoding: JSON_ENCODING.to_owned(),
        metadata: BTreeMap::new(),
    }
}

#[derive(Debug)]
struct Channel {
    spec: ChannelSpec,
    declared: bool,
    last_time: Option<u64>,
    sequence: u32,
    count: u64,
}

/// Every channel of the log, indexed by [`ChannelId`].
#[derive(Debug, Default)]
pub(crate) struct Channels {
    channels: Vec<Channel>,
}

impl Channels {
    /// The id the next [`Self::push`] gives.
    pub(crate) fn next_id(&self) -> ChannelId {
        ChannelId(u16::try_from(self.channels.len()).unwrap_or(u16::MAX))
    }

    /// Adds a channel (not yet declared to any sink) and returns its id.
    pub(crate) fn push(&mut self, mut spec: ChannelSpec) -> ChannelId {
        let id = self.next_id();
        spec.id = id;
        self.channels.push(Channel { spec, declared: false, last_time: None, sequence: 0, count: 0 });
        id
    }

    /// Replaces the description of a channel that is not declared yet (a schema known late).
    pub(crate) fn respecify(&mut self, id: ChannelId, mut spec: ChannelSpec) {
        if let Some(c) = self.channels.get_mut(usize::from(id.0))
            && !c.declared
        {
            spec.id = id;
            c.spec = spec;
        }
    }

    /// Declares channel `id` to `sink` (once).
    pub(crate) fn declare<S: Sink + ?Sized>(&mut self, id: ChannelId, sink: &mut S) -> Result<()> {
        let Some(c) = self.channels.get_mut(usize::from(id.0)) else { return Err(unknown(id)) };
        if !c.declared {
            sink.add_channel(&c.spec)?;
            c.declared = true;
        }
        Ok(())
    }

    /// The log time for the next message on `id`: `desired`, or 1 ns after the channel's
    /// previous message if that is not later.
    pub(crate) fn stamp(&mut self, id: ChannelId, desired: u64) -> u64 {
        let Some(c) = self.channels.get_mut(usize::from(id.0)) else { return desired };
        let t = strictly_after(c.last_time, desired);
        c.last_time = Some(t);
        t
    }

    /// Hands `data` to `sink` as the next message on `id` at log time `t` (from [`Self::stamp`]);
    /// `latch`: see [`OutMessage::latch`].
    pub(crate) fn write<S: Sink + ?Sized>(
        &mut self,
        sink: &mut S,
        id: ChannelId,
        t: u64,
        data: &[u8],
        latch: Option<u16>,
    ) -> Result<()> {
        self.declare(id, sink)?;
        let Some(c) = self.channels.get_mut(usize::from(id.0)) else { return Err(unknown(id)) };
        sink.write(&OutMessage { channel: id, sequence: c.sequence, log_time_ns: t, data, latch })?;
        c.sequence = c.sequence.wrapping_add(1);
        c.count += 1;
        Ok(())
    }

    /// Messages written per topic, every channel included.
    pub(crate) fn counts(&self) -> BTreeMap<String, u64> {
        self.channels.iter().map(|c| (c.spec.topic.clone(), c.count)).collect()
    }
}

fn unknown(id: ChannelId) -> RecordError {
    RecordError::input("channel", format!("no channel #{}", id.0))
}
