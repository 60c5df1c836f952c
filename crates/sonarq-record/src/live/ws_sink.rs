//! [`WsSink`]: the log's channels as raw channels of a Foxglove SDK context that a WebSocket
//! server serves — the same topics, schemas, encodings and metadata as the MCAP file.

use std::sync::Arc;

use foxglove::{ChannelBuilder, Context, RawChannel};

use super::latch::Latch;
use crate::error::{RecordError, Result};
use crate::sink::{ChannelSpec, OutMessage, Sink};

/// A [`Sink`] publishing to the viewers of a Foxglove WebSocket server (through its context).
pub(crate) struct WsSink {
    context: Arc<Context>,
    latch: Arc<Latch>,
    /// The SDK channel of each [`crate::ChannelId`], by index.
    channels: Vec<Option<Arc<RawChannel>>>,
}

impl WsSink {
    /// A sink declaring its channels on `context`, whose server has `latch` as its listener.
    pub(crate) fn new(context: Arc<Context>, latch: Arc<Latch>) -> Self {
        Self { context, latch, channels: Vec::new() }
    }
}

impl Sink for WsSink {
    fn add_channel(&mut self, channel: &ChannelSpec) -> Result<()> {
        let raw = ChannelBuilder::new(channel.topic.as_str())
            .schema(channel.schema.clone())
            .message_encoding(channel.message_encoding.as_str())
            .metadata(channel.metadata.clone())
            .context(&self.context)
            .build_raw()
            .map_err(RecordError::Live)?;
        self.latch.add(Arc::clone(&raw));
        let index = usize::from(channel.id.0);
        if self.channels.len() <= index {
            self.channels.resize(index + 1, None);
        }
        self.channels[index] = Some(raw);
        Ok(())
    }

    fn write(&mut self, message: &OutMessage<'_>) -> Result<()> {
        let Some(Some(raw)) = self.channels.get(usize::from(message.channel.0)) else {
            return Err(RecordError::input("channel", format!("#{} was never declared", message.channel.0)));
        };
        self.latch.publish(raw, message.data, message.log_time_ns, message.latch);
        Ok(())
    }
}
