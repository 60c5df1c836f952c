//! A Foxglove WebSocket viewer for tests, written from the protocol spec (not the SDK's code):
//! it connects with the subprotocol `foxglove.sdk.v1`, subscribes to every channel it is
//! advertised, and keeps each message it is sent. Shared by sonarq-record's live tests and the
//! CLI's (`#[path]`), so it depends on nothing but `tungstenite`, `base64`, `serde_json` and
//! `mcap` (for [`file_channels`]).

use std::collections::BTreeMap;
use std::net::TcpStream;
use std::time::{Duration, Instant};

use base64::Engine;
use tungstenite::client::IntoClientRequest;
use tungstenite::{Message, WebSocket};

/// The subprotocol the SDK's server speaks (protocol v1, schemas inline).
pub const SUBPROTOCOL: &str = "foxglove.sdk.v1";

/// One advertised channel, its schema decoded (protobuf schemas travel in base64).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Advertised {
    /// Topic.
    pub topic: String,
    /// Message encoding.
    pub encoding: String,
    /// Schema name.
    pub schema_name: String,
    /// Schema encoding.
    pub schema_encoding: String,
    /// Schema data as the file would hold it.
    pub schema: Vec<u8>,
}

/// One message data frame.
#[derive(Debug, Clone)]
pub struct Received {
    /// The channel's topic.
    pub topic: String,
    /// Log time, ns.
    pub log_time: u64,
    /// The encoded message.
    pub data: Vec<u8>,
}

/// A connected viewer.
pub struct Viewer {
    socket: WebSocket<TcpStream>,
    /// Advertised channels by id.
    pub channels: BTreeMap<u64, Advertised>,
    /// Message data in arrival order.
    pub received: Vec<Received>,
    /// Whether the server closed the connection.
    pub closed: bool,
}

impl Viewer {
    /// Connects to `url` (`ws://host:port`).
    ///
    /// # Panics
    /// If the connection or the handshake fails, or the server picks another subprotocol.
    pub fn connect(url: &str) -> Self {
        let host_port = url.strip_prefix("ws://").expect("a ws:// URL");
        let stream = TcpStream::connect(host_port).unwrap_or_else(|e| panic!("connecting to {url}: {e}"));
        stream.set_read_timeout(Some(Duration::from_millis(100))).expect("read timeout");
        let mut request = url.into_client_request().expect("a request");
        request.headers_mut().insert("Sec-WebSocket-Protocol", SUBPROTOCOL.parse().expect("a header"));
        let (socket, response) = tungstenite::client::client(request, stream)
            .unwrap_or_else(|e| panic!("handshake with {url}: {e}"));
        let chosen = response.headers().get("Sec-WebSocket-Protocol").and_then(|v| v.to_str().ok());
        assert_eq!(chosen, Some(SUBPROTOCOL), "the server speaks {SUBPROTOCOL}");
        Self { socket, channels: BTreeMap::new(), received: Vec::new(), closed: false }
    }

    /// Reads until `done(self)` holds, the server closes the connection, or `timeout` passes;
    /// returns whether `done` held.
    ///
    /// # Panics
    /// On a malformed frame or a read error other than the timeout.
    pub fn read_until(&mut self, timeout: Duration, done: impl Fn(&Self) -> bool) -> bool {
        let deadline = Instant::now() + timeout;
        while !done(self) {
            if self.closed || Instant::now() > deadline {
                return false;
            }
            match self.socket.read() {
                Ok(Message::Text(text)) => self.on_text(&text),
                Ok(Message::Binary(data)) => self.on_binary(&data),
                // No frame yet, or a signal (a test's child process ending) cut the wait short.
                Err(tungstenite::Error::Io(e))
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::WouldBlock
                            | std::io::ErrorKind::TimedOut
                            | std::io::ErrorKind::Interrupted
                    ) => {}
                // A close frame, or the connection reset as the server stopped.
                Ok(Message::Close(_))
                | Err(
                    tungstenite::Error::ConnectionClosed
                    | tungstenite::Error::AlreadyClosed
                    | tungstenite::Error::Protocol(_),
                ) => self.closed = true,
                Ok(_) => {}
                Err(e) => panic!("reading from the server: {e}"),
            }
        }
        true
    }

    /// The messages received on `topic`.
    pub fn on(&self, topic: &str) -> Vec<&Received> {
        self.received.iter().filter(|r| r.topic == topic).collect()
    }

    /// The advertised channels by topic, to compare with [`file_channels`].
    pub fn channels_by_topic(&self) -> BTreeMap<String, Advertised> {
        self.channels.values().map(|c| (c.topic.clone(), c.clone())).collect()
    }

    fn on_text(&mut self, text: &str) {
        let msg: serde_json::Value = serde_json::from_str(text).expect("a JSON text frame");
        if msg["op"] != "advertise" {
            return;
        }
        let mut fresh = Vec::new();
        for c in msg["channels"].as_array().expect("advertise has channels") {
            let field = |name: &str| c[name].as_str().unwrap_or_default().to_owned();
            let id = c["id"].as_u64().expect("a channel id");
            let schema_encoding = field("schemaEncoding");
            let schema = if schema_encoding == "protobuf" {
                base64::engine::general_purpose::STANDARD.decode(field("schema")).expect("base64 schema")
            } else {
                field("schema").into_bytes()
            };
            let advertised = Advertised {
                topic: field("topic"),
                encoding: field("encoding"),
                schema_name: field("schemaName"),
                schema_encoding,
                schema,
            };
            fresh.push((id, advertised.topic.clone()));
            self.channels.insert(id, advertised);
        }
        // `/tf` last: when its standing messages arrive, every other subscription is in place.
        fresh.sort_by_key(|(_, topic)| topic == "/tf");
        let subscriptions: Vec<_> =
            fresh.iter().map(|(id, _)| serde_json::json!({ "id": id, "channelId": id })).collect();
        let subscribe = serde_json::json!({ "op": "subscribe", "subscriptions": subscriptions });
        self.socket.send(Message::text(subscribe.to_string())).expect("subscribe");
    }

    fn on_binary(&mut self, data: &[u8]) {
        // Opcode 0x01, message data: subscription id (u32 LE), log time (u64 LE), payload.
        let Some((&1, rest)) = data.split_first() else { return };
        assert!(rest.len() >= 12, "a message data frame has a 12-byte header");
        let subscription = u64::from(u32::from_le_bytes(rest[..4].try_into().expect("4 bytes")));
        let log_time = u64::from_le_bytes(rest[4..12].try_into().expect("8 bytes"));
        let topic = self.channels.get(&subscription).map(|c| c.topic.clone()).expect("a subscribed channel");
        self.received.push(Received { topic, log_time, data: rest[12..].to_vec() });
    }
}

/// The channels of a finished MCAP file (its summary), by topic, as a viewer is advertised them.
///
/// # Panics
/// If the file has no summary or a channel has no schema.
pub fn file_channels(mcap_bytes: &[u8]) -> BTreeMap<String, Advertised> {
    let summary = mcap::Summary::read(mcap_bytes).expect("a summary that parses").expect("a finished file");
    summary
        .channels
        .values()
        .map(|c| {
            let schema = c.schema.as_ref().expect("every channel has a schema");
            let advertised = Advertised {
                topic: c.topic.clone(),
                encoding: c.message_encoding.clone(),
                schema_name: schema.name.clone(),
                schema_encoding: schema.encoding.clone(),
                schema: schema.data.to_vec(),
            };
            (c.topic.clone(), advertised)
        })
        .collect()
}
