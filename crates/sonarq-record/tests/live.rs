//! The live view against a real WebSocket client (`common::viewer`, written from the Foxglove
//! WebSocket protocol spec): every topic of the file is advertised with the file's schema, the
//! messages are the file's bytes, a viewer that connects later still gets the scene and the
//! mounts, and a taken port is a clear error.
#![cfg(feature = "websocket")]

pub mod common;

use std::sync::atomic::AtomicBool;
use std::sync::mpsc;
use std::thread;
use std::time::Duration;

use common::viewer::{Received, Viewer, file_channels};
use common::{read_messages, scene, step};
use foxglove::messages::{FrameTransform, LaserScan, SceneUpdate};
use prost::Message as _;
use serde::Serialize;
use sonarq_record::live::{LiveConfig, LiveRate, LiveView};
use sonarq_record::{RecordConfig, RecordError, Recorder};

const STEPS: u64 = 45;
/// Steps per second while watched: every step published, 1.5 s in all.
const RATE: f64 = 30.0;
const READ_TIMEOUT: Duration = Duration::from_secs(20);

#[derive(Serialize)]
struct Row {
    window: u64,
    failures: u64,
}

fn live_config(rate: LiveRate) -> LiveConfig {
    LiveConfig { enabled: true, port: 0, rate, ..LiveConfig::default() }
}

/// Feeds the fixture's steps, with a window row every 15 steps, to the file and the live view.
fn feed(live: &mut LiveView, mut rec: Option<&mut Recorder>) {
    let stop = AtomicBool::new(false);
    for s in 0..STEPS {
        live.pace(s, &stop);
        let publish = live.wants(s);
        let st = step(s);
        live.step(&st.record(), publish).expect("live step");
        if let Some(rec) = rec.as_deref_mut() {
            rec.record_step(&st.record()).expect("file step");
        }
        if (s + 1) % 15 == 0 {
            let row = Row { window: s / 15, failures: s % 2 };
            live.metrics(s, &row).expect("live row");
            if let Some(rec) = rec.as_deref_mut() {
                rec.record_metrics(s, &row).expect("file row");
            }
        }
    }
}

/// A viewer on its own thread, connected to `url`: it says when its subscriptions are in place
/// (the standing `/tf` mounts arrived), then when it has every step's `/agent` message (the
/// server drops what is still queued when it stops), and returns when the server closes.
fn watch(url: String) -> (mpsc::Receiver<&'static str>, thread::JoinHandle<Viewer>) {
    let (tx, rx) = mpsc::channel();
    let handle = thread::spawn(move || {
        let mut viewer = Viewer::connect(&url);
        assert!(viewer.read_until(READ_TIMEOUT, |v| !v.on("/tf").is_empty()), "the mounts arrive");
        tx.send("subscribed").expect("the test waits");
        if viewer.read_until(READ_TIMEOUT, |v| v.on("/agent").len() as u64 == STEPS) {
            tx.send("drained").expect("the test waits");
        }
        viewer.read_until(READ_TIMEOUT, |v| v.closed);
        viewer
    });
    (rx, handle)
}

#[test]
fn a_viewer_gets_every_topic_of_the_file_with_its_schema_and_bytes() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("run.mcap");
    let record = RecordConfig::default();
    let mut rec = Recorder::create(&path, &record, &scene()).expect("recorder");
    let mut live =
        LiveView::start(&live_config(LiveRate::StepsPerSecond(RATE)), &record, &scene()).expect("live");
    let (said, viewer) = watch(live.url().to_owned());
    assert_eq!(said.recv_timeout(READ_TIMEOUT), Ok("subscribed"));
    feed(&mut live, Some(&mut rec));
    // If steps were lost, this times out and the counts below say which.
    let _ = said.recv_timeout(READ_TIMEOUT);
    let published = live.finish().expect("finish the live view");
    rec.finish().expect("finish the file");
    let viewer = viewer.join().expect("the viewer thread");

    let bytes = std::fs::read(&path).expect("run.mcap");
    let channels = file_channels(&bytes);
    assert_eq!(channels.len(), 15, "8 sonars and 7 other topics");
    assert_eq!(viewer.channels_by_topic(), channels, "the file's topics, encodings and schemas exactly");
    let (file, err) = read_messages(&bytes, false);
    assert!(err.is_none(), "{err:?}");

    // Every step was published (30 steps a second is under the cap): the same bytes at the same
    // simulated times as the file's, for every step-borne topic.
    assert_eq!(published.recorded_steps, STEPS, "every step went out");
    for topic in ["/sonar/0", "/sonar/7", "/sonar/cones", "/agent"] {
        let live_msgs = viewer.on(topic);
        assert_eq!(live_msgs.len() as u64, STEPS, "{topic}: one message per step");
        for r in live_msgs {
            let m = file.iter().find(|m| m.topic == topic && m.log_time == r.log_time);
            assert_eq!(m.map(|m| &m.data), Some(&r.data), "{topic} at {} ns: the file's bytes", r.log_time);
        }
    }
    let scan = LaserScan::decode(viewer.on("/sonar/0")[0].data.as_slice()).expect("a LaserScan");
    assert_eq!((scan.frame_id.as_str(), scan.ranges.len()), ("sonar_0", 5));
    let tf: Vec<FrameTransform> = viewer
        .on("/tf")
        .iter()
        .map(|r| FrameTransform::decode(r.data.as_slice()).expect("a transform"))
        .collect();
    let poses = tf.iter().filter(|t| t.parent_frame_id == "world" && t.child_frame_id == "robot").count();
    assert_eq!(poses as u64, STEPS, "world → robot once per step");
    for i in 0..8 {
        assert!(tf.iter().any(|t| t.child_frame_id == format!("sonar_{i}")), "the mount of sonar {i}");
    }
    assert!(!viewer.on("/metrics").is_empty(), "window rows after /metrics was advertised");
    assert_times_never_go_back(&viewer.received);
}

#[test]
fn a_viewer_that_connects_later_still_gets_the_scene_the_mounts_and_the_latest_row() {
    let record = RecordConfig::default();
    // Paced (so every window row goes out) but fast: the feed takes no time.
    let mut live =
        LiveView::start(&live_config(LiveRate::StepsPerSecond(1e6)), &record, &scene()).expect("live");
    feed(&mut live, None);
    assert_eq!(live.viewers(), 0);
    let mut viewer = Viewer::connect(live.url());
    let got_scene = viewer.read_until(READ_TIMEOUT, |v| {
        !v.on("/world").is_empty() && v.on("/tf").len() >= 8 && !v.on("/metrics").is_empty()
    });
    assert!(got_scene, "the standing messages are re-sent on subscribe: {:?}", viewer.received.len());
    let world = SceneUpdate::decode(viewer.on("/world")[0].data.as_slice()).expect("a SceneUpdate");
    let walls = world.entities.iter().find(|e| e.id == "walls").map_or(0, |e| e.cubes.len());
    assert_eq!(walls, 4, "the box's walls");
    let mounts: Vec<String> = viewer
        .on("/tf")
        .iter()
        .map(|r| FrameTransform::decode(r.data.as_slice()).expect("a transform").child_frame_id)
        .collect();
    assert_eq!(mounts, (0..8).map(|i| format!("sonar_{i}")).collect::<Vec<_>>());
    // No step was published (no viewer): the scene and mounts keep their times, and the latest
    // window row stands at its own.
    let (rows, standing): (Vec<&Received>, Vec<&Received>) =
        viewer.received.iter().partition(|r| r.topic == "/metrics");
    assert!(standing.iter().all(|r| r.log_time < 1_000), "{:?}", standing[0].log_time);
    let row: serde_json::Value =
        serde_json::from_slice(&rows.first().expect("the latest row").data).expect("JSON");
    assert_eq!(row["window"], 2, "the last of the 3 windows: {row}");
    live.finish().expect("finish");
}

#[test]
fn a_taken_port_is_an_error_naming_the_address_and_port() {
    let taken = std::net::TcpListener::bind("127.0.0.1:0").expect("a port");
    let port = taken.local_addr().expect("its address").port();
    let config = LiveConfig { port, ..live_config(LiveRate::Realtime) };
    let err = LiveView::start(&config, &RecordConfig::default(), &scene()).expect_err("the port is taken");
    assert!(matches!(err, RecordError::LiveBind { .. }), "{err:?}");
    let msg = err.to_string();
    assert!(msg.contains(&format!("127.0.0.1:{port}")) && msg.contains("live.port"), "{msg}");
}

#[test]
fn a_live_view_that_is_off_starts_nothing() {
    let off = LiveConfig::default();
    assert!(LiveView::start_if_enabled(&off, &RecordConfig::default(), &scene()).expect("valid").is_none());
    let bad = LiveConfig { rate: LiveRate::StepsPerSecond(0.0), ..live_config(LiveRate::Realtime) };
    let err = LiveView::start_if_enabled(&bad, &RecordConfig::default(), &scene()).expect_err("rate 0");
    assert!(err.to_string().contains("LiveConfig::rate"), "{err}");
}

/// A viewer never sees a topic's log time decrease (Foxglove would take it for a seek).
fn assert_times_never_go_back(received: &[Received]) {
    let mut last = std::collections::BTreeMap::new();
    for r in received {
        let prev = last.insert(r.topic.as_str(), r.log_time).unwrap_or(0);
        assert!(r.log_time >= prev, "{}: {} after {prev}", r.topic, r.log_time);
    }
}
