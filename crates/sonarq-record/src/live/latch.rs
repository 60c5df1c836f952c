//! [`Latch`]: each live channel's standing messages (see [`OutMessage::latch`]), re-sent to a
//! viewer that subscribes later — the scene, the sonar mounts, the latest path and metrics row reach a viewer
//! that connects mid-run at once.
//!
//! Every live message goes out under the latch's one lock, and a re-sent message carries its
//! channel's latest log time, so a viewer never sees a channel's time go backwards (Foxglove
//! takes a step back in time for a seek and clears its panels).
//!
//! [`OutMessage::latch`]: crate::OutMessage::latch

use std::collections::{BTreeMap, HashMap};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};

use foxglove::websocket::{ChannelView, Client, ServerListener};
use foxglove::{ChannelId, PartialMetadata, RawChannel};

/// The live channels' standing messages; the server's listener for subscriptions.
#[derive(Default)]
pub(crate) struct Latch {
    channels: Mutex<HashMap<ChannelId, Latched>>,
}

/// One channel's standing messages, by slot, and its latest log time.
struct Latched {
    raw: Arc<RawChannel>,
    last_time_ns: u64,
    standing: BTreeMap<u16, Vec<u8>>,
}

impl Latch {
    /// Registers a channel that [`Latch::publish`] will be given messages of.
    pub(crate) fn add(&self, raw: Arc<RawChannel>) {
        let id = raw.id();
        self.lock().insert(id, Latched { raw, last_time_ns: 0, standing: BTreeMap::new() });
    }

    /// Logs `data` on `raw` at `log_time_ns` to every subscribed viewer; with `latch`, keeps it
    /// as the channel's standing message in that slot (replacing the slot's previous one).
    pub(crate) fn publish(&self, raw: &RawChannel, data: &[u8], log_time_ns: u64, latch: Option<u16>) {
        let mut channels = self.lock();
        if let Some(c) = channels.get_mut(&raw.id()) {
            c.last_time_ns = c.last_time_ns.max(log_time_ns);
            if let Some(slot) = latch {
                let kept = c.standing.entry(slot).or_default();
                kept.clear();
                kept.extend_from_slice(data);
            }
        }
        raw.log_with_meta(data, PartialMetadata::with_log_time(log_time_ns));
    }

    fn lock(&self) -> MutexGuard<'_, HashMap<ChannelId, Latched>> {
        // The map stays consistent whatever panicked while it was held: use it.
        self.channels.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

impl ServerListener for Latch {
    /// Re-sends the channel's standing messages to the new subscriber alone.
    fn on_subscribe(&self, client: Client, channel: ChannelView<'_>) {
        let channels = self.lock();
        let Some(c) = channels.get(&channel.id()) else { return };
        let meta = PartialMetadata::with_log_time(c.last_time_ns);
        for data in c.standing.values() {
            c.raw.log_with_meta_to_sink(data, meta, client.sink_id());
        }
    }
}
