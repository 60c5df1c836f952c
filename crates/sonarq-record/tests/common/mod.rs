//! Shared fixtures: a Pioneer-like robot with the paper's 8 sonars (5-ray cones) in a 10 m box,
//! driving a deterministic loop, plus helpers to read an MCAP file back and decode its messages,
//! and a Foxglove WebSocket viewer ([`viewer`]).

pub mod viewer;

use std::collections::BTreeMap;

use sonarq_record::{SceneInfo, SonarInfo, StepRecord};

/// Rays per sonar cone in the fixtures.
pub const RAYS: usize = 5;

/// The paper's sonar ring (DESIGN.md: p2dx), index 0 the leftmost, 15° cones of 5 rays.
pub fn scene() -> SceneInfo {
    let mounts = [
        (0.075, 0.130, 90.0),
        (0.115, 0.115, 50.0),
        (0.150, 0.080, 30.0),
        (0.170, 0.025, 10.0),
        (0.170, -0.025, -10.0),
        (0.150, -0.080, -30.0),
        (0.115, -0.115, -50.0),
        (0.075, -0.130, -90.0),
    ];
    SceneInfo {
        world_name: "test box".into(),
        segments: vec![
            [0.0, 0.0, 10.0, 0.0],
            [10.0, 0.0, 10.0, 10.0],
            [10.0, 10.0, 0.0, 10.0],
            [0.0, 10.0, 0.0, 0.0],
        ],
        footprint: vec![
            [0.18, 0.11],
            [0.10, 0.19],
            [-0.18, 0.19],
            [-0.26, 0.11],
            [-0.26, -0.11],
            [-0.18, -0.19],
            [0.10, -0.19],
            [0.18, -0.11],
        ],
        sonars: mounts
            .iter()
            .map(|&(x, y, deg)| SonarInfo {
                x,
                y,
                heading_rad: f64::to_radians(deg),
                beam_width_rad: 15f64.to_radians(),
                rays: RAYS,
                max_range_m: 5.0,
            })
            .collect(),
        movers: Vec::new(),
    }
}

/// Owned data for one step, so tests can build `StepRecord`s that borrow it.
#[derive(Debug, Clone)]
pub struct OwnedStep {
    /// See [`StepRecord::step`].
    pub step: u64,
    /// See [`StepRecord::pose`].
    pub pose: [f64; 3],
    /// See [`StepRecord::ray_ranges`].
    pub ranges: Vec<f64>,
    /// See [`StepRecord::readings_m`].
    pub readings: Vec<f64>,
    /// See [`StepRecord::x`].
    pub x: Vec<f64>,
    /// See [`StepRecord::cluster`].
    pub cluster: usize,
    /// See [`StepRecord::action`].
    pub action: usize,
    /// See [`StepRecord::td_error`].
    pub td_error: Option<f64>,
    /// See [`StepRecord::q_row`].
    pub q_row: Vec<f64>,
    /// See [`StepRecord::reward`].
    pub reward: f64,
}

impl OwnedStep {
    /// The borrowed view the recorder takes.
    pub fn record(&self) -> StepRecord<'_> {
        StepRecord {
            step: self.step,
            pose: self.pose,
            ray_ranges: &self.ranges,
            readings_m: &self.readings,
            x: &self.x,
            cluster: self.cluster,
            action: self.action,
            td_error: self.td_error,
            q_row: &self.q_row,
            reward: self.reward,
            movers: &[],
        }
    }
}

/// A deterministic pseudo-random stream in [0, 1) (`SplitMix64`), so fixtures need no RNG crate.
pub fn unit(seed: u64) -> f64 {
    let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

/// Step `step` of a robot driving a 3 m circle round the box's centre, with full-precision
/// ranges as a simulator would give them; every 11th ray has no echo (`f64::INFINITY`), and
/// sonar 7 has none at all on every 5th step.
pub fn step(step: u64) -> OwnedStep {
    let a = step as f64 * 0.03;
    let pose = [5.0 + 3.0 * a.cos(), 5.0 + 3.0 * a.sin(), a + std::f64::consts::FRAC_PI_2];
    let ranges: Vec<f64> = (0..8 * RAYS as u64)
        .map(|j| {
            let blind = j % 11 == 3 || (step.is_multiple_of(5) && j >= 7 * RAYS as u64);
            if blind { f64::INFINITY } else { 0.2 + 4.8 * unit(step * 1000 + j) }
        })
        .collect();
    let readings: Vec<f64> = ranges
        .chunks(RAYS)
        .map(|c| c.iter().copied().filter(|r| r.is_finite()).fold(5.0, f64::min))
        .collect();
    let x = readings.iter().map(|r| (5.0 - r) / 4.8 + unit(step ^ 0x77) * 1e-9).collect();
    let cluster = (unit(step ^ 0xABCD) * 30.0) as usize;
    OwnedStep {
        step,
        pose,
        ranges,
        readings,
        x,
        cluster,
        action: (step % 3) as usize,
        td_error: if step.is_multiple_of(17) { None } else { Some(unit(step ^ 0x4D) * 0.2 - 0.1) },
        q_row: vec![unit(step ^ 1) * 0.2 - 0.1, unit(step ^ 2) * 0.2 - 0.1, unit(step ^ 3) * 0.2 - 0.1],
        reward: if step % 97 == 96 { -1.0 } else { 0.0 },
    }
}

/// One message as read back.
#[derive(Debug, Clone)]
pub struct ReadMessage {
    /// Channel topic.
    pub topic: String,
    /// Schema name.
    pub schema_name: String,
    /// Schema encoding.
    pub schema_encoding: String,
    /// Schema data.
    pub schema_data: Vec<u8>,
    /// Channel message encoding.
    pub message_encoding: String,
    /// Log time, ns.
    pub log_time: u64,
    /// Publish time, ns.
    pub publish_time: u64,
    /// Per-channel sequence number.
    pub sequence: u32,
    /// The encoded message.
    pub data: Vec<u8>,
}

impl ReadMessage {
    /// The message parsed as JSON.
    ///
    /// # Panics
    /// If it is not JSON.
    pub fn json(&self) -> serde_json::Value {
        assert_eq!(self.message_encoding, "json", "{} is JSON", self.topic);
        serde_json::from_slice(&self.data)
            .unwrap_or_else(|e| panic!("message on {} is not JSON: {e}", self.topic))
    }

    /// The message decoded as the SDK's protobuf type `M`.
    ///
    /// # Panics
    /// If it is not protobuf, or does not decode as `M`.
    pub fn decode<M: prost::Message + Default>(&self) -> M {
        assert_eq!(self.message_encoding, "protobuf", "{} is protobuf", self.topic);
        M::decode(self.data.as_slice())
            .unwrap_or_else(|e| panic!("message on {} does not decode: {e}", self.topic))
    }
}

/// Every message of `bytes` (an MCAP file) in file order, and the error that ended the stream
/// early, if any. With `tolerate_truncation` the end magic is not required.
///
/// # Panics
/// If a channel has no schema.
pub fn read_messages(bytes: &[u8], tolerate_truncation: bool) -> (Vec<ReadMessage>, Option<mcap::McapError>) {
    let stream = if tolerate_truncation {
        mcap::MessageStream::new_with_options(bytes, mcap::read::Options::IgnoreEndMagic.into())
    } else {
        mcap::MessageStream::new(bytes)
    };
    let stream = match stream {
        Ok(s) => s,
        Err(e) => return (Vec::new(), Some(e)),
    };
    let mut out = Vec::new();
    for item in stream {
        let message = match item {
            Ok(m) => m,
            Err(e) => return (out, Some(e)),
        };
        let schema = message.channel.schema.as_ref().expect("every channel has a schema");
        out.push(ReadMessage {
            topic: message.channel.topic.clone(),
            schema_name: schema.name.clone(),
            schema_encoding: schema.encoding.clone(),
            schema_data: schema.data.to_vec(),
            message_encoding: message.channel.message_encoding.clone(),
            log_time: message.log_time,
            publish_time: message.publish_time,
            sequence: message.sequence,
            data: message.data.to_vec(),
        });
    }
    (out, None)
}

/// The policy steps on `/agent`, in file order.
pub fn agent_steps(messages: &[ReadMessage]) -> Vec<u64> {
    messages.iter().filter(|m| m.topic == "/agent").filter_map(|m| m.json()["step"].as_u64()).collect()
}

/// Messages per topic.
pub fn counts(messages: &[ReadMessage]) -> BTreeMap<String, u64> {
    let mut counts = BTreeMap::new();
    for m in messages {
        *counts.entry(m.topic.clone()).or_insert(0) += 1;
    }
    counts
}

/// Asserts log times strictly increase within every topic.
///
/// # Panics
/// If they do not.
pub fn assert_strictly_increasing_per_topic(messages: &[ReadMessage]) {
    let mut last: BTreeMap<&str, u64> = BTreeMap::new();
    for m in messages {
        if let Some(&prev) = last.get(m.topic.as_str()) {
            assert!(m.log_time > prev, "{}: log time {} after {}", m.topic, m.log_time, prev);
        }
        last.insert(&m.topic, m.log_time);
    }
}
