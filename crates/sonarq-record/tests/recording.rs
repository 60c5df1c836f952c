//! `run.mcap` read back with the `mcap` crate and decoded with the Foxglove SDK's protobuf types:
//! schemas and encodings, fields, counts against `finish()`, strictly increasing times.

pub mod common;

use std::collections::BTreeMap;

use common::{
    RAYS, ReadMessage, agent_steps, assert_strictly_increasing_per_topic, counts, read_messages, scene, step,
};
use foxglove::Encode;
use foxglove::messages::{FrameTransform, LaserScan, Log, Quaternion, SceneUpdate, Timestamp, Vector3};
use serde::Serialize;
use serde_json::Value;
use sonarq_record::{Compression, Event, EventKind, RecordConfig, RecordError, RecordStats, Recorder};

const STEPS: u64 = 300;
const WINDOW: u64 = 100;
/// Recovery moves logged after each fixture failure.
const MOVES: usize = 3;

/// A window row as a caller might keep it.
#[derive(Debug, Serialize)]
struct Row {
    window: u64,
    end_step: u64,
    steps: u64,
    distance_m: f64,
    failures: u64,
    coverage: f64,
}

/// The poses after the recovery moves that follow a failure at `pose`: backing off and turning.
fn recovery_poses(pose: [f64; 3]) -> Vec<[f64; 3]> {
    (1..=MOVES)
        .map(|k| {
            let back = 0.05 * k as f64;
            [pose[0] - back * pose[2].cos(), pose[1] - back * pose[2].sin(), pose[2] + 0.2 * k as f64]
        })
        .collect()
}

/// Records `STEPS` fixture steps with failures, recoveries, a reset and window rows; returns the
/// stats and the file.
fn record(config: &RecordConfig) -> (RecordStats, Vec<u8>) {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("run.mcap");
    let mut rec = Recorder::create(&path, config, &scene()).expect("create");
    for s in 0..STEPS {
        let st = step(s);
        rec.record_step(&st.record()).expect("record step");
        if st.reward < 0.0 {
            let kind = EventKind::Failure { bumped: true, danger: false };
            rec.record_event(&Event { step: s, kind, detail: String::new() }).expect("failure event");
            rec.record_recovery(s, &recovery_poses(st.pose)).expect("recovery poses");
            // Same step, same channel: must still get a later log time.
            let kind = EventKind::Recovery { moves: MOVES as u32 };
            rec.record_event(&Event { step: s, kind, detail: String::new() }).expect("recovery event");
        }
        if s == 150 {
            let kind = EventKind::ExternalReset { moves: 40 };
            rec.record_event(&Event { step: s, kind, detail: "stuck".into() }).expect("reset event");
        }
        if (s + 1) % WINDOW == 0 {
            let row = Row {
                window: s / WINDOW,
                end_step: s + 1,
                steps: WINDOW,
                distance_m: 9.5,
                failures: 1,
                coverage: 0.25,
            };
            rec.record_metrics(s, &row).expect("metrics");
        }
    }
    let stats = rec.finish().expect("finish");
    let bytes = std::fs::read(&path).expect("read back");
    (stats, bytes)
}

fn ns(t: Option<Timestamp>, what: &str) -> u64 {
    t.unwrap_or_else(|| panic!("{what} has a timestamp")).total_nanos()
}

fn unit_quaternion(q: Option<Quaternion>, what: &str) -> Quaternion {
    let q = q.unwrap_or_else(|| panic!("{what} has a rotation"));
    let n = q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w;
    assert!((n - 1.0).abs() < 1e-5, "{what} is a unit quaternion: |q|² = {n}");
    q
}

fn vector(v: Option<Vector3>, what: &str) -> Vector3 {
    let v = v.unwrap_or_else(|| panic!("{what} is set"));
    assert!(v.x.is_finite() && v.y.is_finite() && v.z.is_finite(), "{what} is finite");
    v
}

/// The schema the SDK gives for `M`, as (name, encoding, data).
fn sdk_schema<M: Encode>() -> (String, String, Vec<u8>) {
    let s = M::get_schema().expect("the SDK gives a schema");
    (s.name, s.encoding, s.data.to_vec())
}

/// Checks `m`'s schema against the SDK's (Foxglove types) or its JSON Schema (sonarq's own).
fn check_schema(m: &ReadMessage) {
    assert_eq!(m.publish_time, m.log_time, "{}: publish time", m.topic);
    let sdk = match m.schema_name.as_str() {
        "foxglove.FrameTransform" => Some(sdk_schema::<FrameTransform>()),
        "foxglove.LaserScan" => Some(sdk_schema::<LaserScan>()),
        "foxglove.SceneUpdate" => Some(sdk_schema::<SceneUpdate>()),
        "foxglove.Log" => Some(sdk_schema::<Log>()),
        _ => None,
    };
    if let Some((name, encoding, data)) = sdk {
        assert_eq!(
            (m.schema_name.as_str(), m.schema_encoding.as_str()),
            (name.as_str(), "protobuf"),
            "{}",
            m.topic
        );
        assert_eq!(encoding, "protobuf", "the SDK's schema encoding");
        assert_eq!(m.schema_data, data, "{}: the SDK's FileDescriptorSet", m.topic);
        assert_eq!(m.message_encoding, "protobuf", "{}: message encoding", m.topic);
        return;
    }
    assert_eq!(m.schema_encoding, "jsonschema", "{}: schema encoding", m.topic);
    assert_eq!(m.message_encoding, "json", "{}: message encoding", m.topic);
    let schema: Value = serde_json::from_slice(&m.schema_data).expect("schema is JSON");
    assert_eq!(schema["title"], m.schema_name.as_str(), "{}: schema title is its name", m.topic);
    let json = m.json();
    let obj = json.as_object().expect("message is a JSON object");
    let required = schema["required"].as_array().expect("required fields");
    for field in required.iter().filter_map(Value::as_str) {
        assert!(obj.contains_key(field), "{}: {} has field {field}", m.topic, m.schema_name);
        assert!(schema["properties"].get(field).is_some(), "{field} is described");
    }
    assert_eq!(obj.len(), required.len(), "{}: no undeclared field", m.topic);
    let t = &json["timestamp"];
    let (sec, nsec) = (t["sec"].as_u64().expect("sec"), t["nsec"].as_u64().expect("nsec"));
    assert_eq!(sec * 1_000_000_000 + nsec, m.log_time, "{}: timestamp equals log time", m.topic);
}

fn check_message(m: &ReadMessage) {
    check_schema(m);
    let topic = m.topic.as_str();
    match m.schema_name.as_str() {
        "foxglove.FrameTransform" => {
            assert_eq!(topic, "/tf");
            let tf: FrameTransform = m.decode();
            assert_eq!(ns(tf.timestamp, "tf"), m.log_time, "timestamp equals log time");
            let (parent, child) = (tf.parent_frame_id.as_str(), tf.child_frame_id.as_str());
            assert!(
                (parent, child) == ("world", "robot") || (parent == "robot" && child.starts_with("sonar_")),
                "frames {parent} → {child}"
            );
            vector(tf.translation, "translation");
            unit_quaternion(tf.rotation, "rotation");
        }
        "foxglove.LaserScan" => {
            let scan: LaserScan = m.decode();
            assert_eq!(ns(scan.timestamp, "scan"), m.log_time, "timestamp equals log time");
            let i = topic.strip_prefix("/sonar/").expect("scans are on /sonar/<i>");
            assert_eq!(scan.frame_id, format!("sonar_{i}"), "scan frame");
            let pose = scan.pose.expect("scan pose");
            assert_eq!(unit_quaternion(pose.orientation, "scan.pose").w, 1.0, "identity pose");
            let half = 7.5f64.to_radians();
            assert!(
                (scan.start_angle + half).abs() < 1e-12 && (scan.end_angle - half).abs() < 1e-12,
                "∓beam/2"
            );
            assert_eq!(scan.ranges.len(), RAYS, "one range per ray");
            for r in &scan.ranges {
                assert!(r.is_nan() || (0.0..=5.0).contains(r), "NaN or within the sonar's reach: {r}");
            }
        }
        "foxglove.SceneUpdate" => {
            let update: SceneUpdate = m.decode();
            assert!(update.deletions.is_empty(), "nothing deleted");
            for e in &update.entities {
                assert_eq!(ns(e.timestamp, "entity"), m.log_time, "entity time");
                for l in &e.lines {
                    assert!(l.thickness > 0.0 && !l.points.is_empty() && l.color.is_some(), "visible lines");
                }
            }
            match topic {
                "/world" => assert_eq!(m.log_time, 0, "the world is at t = 0"),
                "/robot/path" => {
                    let [e] = &update.entities[..] else { panic!("one path entity") };
                    assert_eq!((e.id.as_str(), e.frame_id.as_str()), ("path", "world"));
                    let [l] = &e.lines[..] else { panic!("one path line") };
                    assert_eq!(l.r#type, 0, "LINE_STRIP");
                    assert!(l.points.len() >= 2, "a path");
                }
                "/sonar/cones" => {
                    assert_eq!(update.entities.len(), 8, "a cone per sonar");
                    for (i, e) in update.entities.iter().enumerate() {
                        assert_eq!(
                            (e.id.clone(), e.frame_id.clone()),
                            (format!("cone_{i}"), format!("sonar_{i}"))
                        );
                        let [tri] = &e.triangles[..] else { panic!("one triangle list per cone") };
                        assert!(!tri.points.is_empty() && tri.points.len() % 3 == 0, "whole triangles");
                        let alpha = tri.color.expect("cone colour").a;
                        assert!(alpha > 0.0 && alpha < 1.0, "translucent: {alpha}");
                    }
                }
                other => panic!("SceneUpdate on {other}"),
            }
        }
        "foxglove.Log" => {
            assert_eq!(topic, "/events");
            let log: Log = m.decode();
            assert_eq!(ns(log.timestamp, "log"), m.log_time, "timestamp equals log time");
            assert!((1..=5).contains(&log.level), "level is DEBUG..FATAL");
            assert!(log.message.starts_with("step "), "message says the step: {}", log.message);
            assert!(!log.name.is_empty(), "named");
        }
        "sonarq.AgentStep" => {
            assert_eq!(topic, "/agent");
            let json = m.json();
            let want = step(json["step"].as_u64().expect("step"));
            assert_eq!(json["cluster"].as_u64(), Some(want.cluster as u64), "cluster");
            assert_eq!(json["action"].as_u64(), Some(want.action as u64), "action");
            match want.td_error {
                None => assert!(json["td_error"].is_null(), "no update: null TD error"),
                Some(d) => assert_eq!(json["td_error"].as_f64(), Some(d), "TD error exact"),
            }
            let q: Vec<f64> =
                json["q_row"].as_array().expect("q_row").iter().filter_map(Value::as_f64).collect();
            assert_eq!(q, want.q_row, "Q row stored exactly");
            assert_eq!(json["reward"].as_f64(), Some(want.reward), "reward");
        }
        "sonarq.WindowMetrics" => assert_eq!(topic, "/metrics"),
        other => panic!("unexpected schema {other} on {topic}"),
    }
}

#[test]
fn every_topic_reads_back_with_the_sdk_schemas_and_encodings() {
    let config = RecordConfig::default();
    let (stats, bytes) = record(&config);
    let (messages, err) = read_messages(&bytes, false);
    assert!(err.is_none(), "a finished file reads to the end: {err:?}");
    let summary =
        mcap::Summary::read(&bytes).expect("summary parses").expect("a finished file has a summary");
    assert_eq!(summary.chunk_indexes.len() as u64, stats.chunks, "chunk count");
    assert!(stats.chunks >= 3, "flushed at each of the 3 windows: {} chunks", stats.chunks);
    assert_eq!(stats.bytes, bytes.len() as u64, "stats.bytes is the file size");

    let schema_of: BTreeMap<&str, (&str, &str)> = summary
        .channels
        .values()
        .map(|c| {
            let s = c.schema.as_ref().expect("schema");
            (c.topic.as_str(), (s.name.as_str(), c.message_encoding.as_str()))
        })
        .collect();
    let mut want = BTreeMap::from([
        ("/world", ("foxglove.SceneUpdate", "protobuf")),
        ("/tf", ("foxglove.FrameTransform", "protobuf")),
        ("/robot/path", ("foxglove.SceneUpdate", "protobuf")),
        ("/sonar/cones", ("foxglove.SceneUpdate", "protobuf")),
        ("/events", ("foxglove.Log", "protobuf")),
        ("/agent", ("sonarq.AgentStep", "json")),
        ("/metrics", ("sonarq.WindowMetrics", "json")),
    ]);
    let sonar_topics: Vec<String> = (0..8).map(|i| format!("/sonar/{i}")).collect();
    for t in &sonar_topics {
        want.insert(t, ("foxglove.LaserScan", "protobuf"));
    }
    assert_eq!(schema_of, want, "topics, schemas and encodings");

    for m in &messages {
        check_message(m);
    }
    assert_strictly_increasing_per_topic(&messages);

    let read = counts(&messages);
    let stated: BTreeMap<String, u64> =
        stats.messages_per_topic.clone().into_iter().filter(|(_, n)| *n > 0).collect();
    assert_eq!(read, stated, "counts per topic agree with finish()");
    assert_eq!(stats.messages, messages.len() as u64, "total");
    assert_eq!(stats.recorded_steps, STEPS, "every step recorded");

    let failures = (0..STEPS).filter(|&s| step(s).reward < 0.0).count() as u64;
    let path_updates = STEPS / config.path_every;
    let expect = |topic: &str| stats.messages_per_topic.get(topic).copied().unwrap_or(0);
    assert_eq!(expect("/world"), 1, "/world once");
    assert_eq!(
        expect("/tf"),
        STEPS + MOVES as u64 * failures + 8 + 8 * path_updates,
        "world→robot per step and per recovery move, the 8 mounts at start and per path"
    );
    for t in &sonar_topics {
        assert_eq!(expect(t), STEPS, "{t} per step");
    }
    assert_eq!(expect("/sonar/cones"), STEPS, "cones per step");
    assert_eq!(expect("/agent"), STEPS, "/agent per step");
    assert_eq!(expect("/robot/path"), path_updates, "/robot/path every 50 recorded steps");
    assert_eq!(expect("/events"), 2 * failures + 1, "failure + recovery each, one reset");
    assert_eq!(expect("/metrics"), STEPS / WINDOW, "one per window");

    // Simulated time: step s at (s + 1) × 100 ms; a window's row at its last step.
    let times =
        |topic: &str| messages.iter().filter(|m| m.topic == topic).map(|m| m.log_time).collect::<Vec<_>>();
    let agent_times = times("/agent");
    assert_eq!(agent_times.first(), Some(&100_000_000), "step 0 at 0.1 s");
    assert_eq!(agent_times.last(), Some(&(STEPS * 100_000_000)), "last step at 30 s");
    assert_eq!(
        times("/metrics"),
        vec![10_000_000_000, 20_000_000_000, 30_000_000_000],
        "at steps 99, 199, 299"
    );

    // The pose is the one given, to 61 µm; the heading to 1e-5 rad.
    let poses: Vec<FrameTransform> = messages
        .iter()
        .filter(|m| m.topic == "/tf" && m.log_time % 100_000_000 == 0 && m.log_time > 0)
        .map(ReadMessage::decode)
        .filter(|tf: &FrameTransform| tf.child_frame_id == "robot")
        .collect();
    assert_eq!(poses.len() as u64, STEPS, "one step pose per step");
    for (s, tf) in poses.iter().enumerate() {
        let want = step(s as u64).pose;
        let got = vector(tf.translation, "translation");
        assert!((got.x - want[0]).abs() <= 3.1e-5 && (got.y - want[1]).abs() <= 3.1e-5, "pose of step {s}");
        let q = unit_quaternion(tf.rotation, "rotation");
        let d = (2.0 * q.z.atan2(q.w) - want[2]).rem_euclid(std::f64::consts::TAU);
        assert!(d.min(std::f64::consts::TAU - d) < 1e-5, "heading of step {s}");
    }

    // Static sensor mounts: sonar_0 is the leftmost, at +90°.
    let mount: FrameTransform = messages
        .iter()
        .filter(|m| m.topic == "/tf")
        .map(ReadMessage::decode)
        .find(|tf: &FrameTransform| tf.child_frame_id == "sonar_0")
        .expect("mount of sonar 0");
    assert!(ns(mount.timestamp, "mount") < 100, "mounts at the start");
    assert!((vector(mount.translation, "mount").y - 0.130).abs() < 1e-12, "sonar_0 mount y");
    assert!(
        (unit_quaternion(mount.rotation, "mount").z - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-9,
        "+90°"
    );
}

#[test]
fn every_k_records_only_multiples_of_k_and_still_logs_events_recoveries_and_metrics() {
    let config = RecordConfig { every: 10, path_every: 5, ..RecordConfig::default() };
    let (stats, bytes) = record(&config);
    let (messages, err) = read_messages(&bytes, false);
    assert!(err.is_none(), "reads to the end: {err:?}");
    assert_strictly_increasing_per_topic(&messages);
    assert_eq!(stats.recorded_steps, STEPS / 10, "every 10th step");
    assert_eq!(agent_steps(&messages), (0..STEPS).step_by(10).collect::<Vec<_>>(), "steps 0, 10, 20, …");
    assert_eq!(stats.messages_per_topic["/metrics"], 3, "metrics whatever the density");
    assert!(stats.messages_per_topic["/events"] > 0, "events whatever the density");
    let failures = (0..STEPS).filter(|&s| step(s).reward < 0.0).count() as u64;
    // Every 5th recorded step, and at finish for steps 291..=299.
    let path_updates = STEPS / 10 / 5 + 1;
    assert_eq!(stats.messages_per_topic["/robot/path"], path_updates, "path updates");
    assert_eq!(
        stats.messages_per_topic["/tf"],
        STEPS / 10 + MOVES as u64 * failures + 8 + 8 * path_updates,
        "recovery poses whatever the density"
    );
    // The path still has every step (5 recorded steps = 50 steps between updates); no failure
    // comes before step 96.
    let path = messages.iter().find(|m| m.topic == "/robot/path").expect("a path");
    let update: SceneUpdate = path.decode();
    assert_eq!(update.entities[0].lines[0].points.len(), 41, "steps 0..=40 at the first update");
    for m in &messages {
        check_message(m);
    }
}

#[test]
fn lz4_and_uncompressed_files_read_back_the_same() {
    let (zstd_stats, zstd) = record(&RecordConfig::default());
    for compression in [Compression::Lz4, Compression::None] {
        let (stats, bytes) = record(&RecordConfig { compression, ..RecordConfig::default() });
        let (messages, err) = read_messages(&bytes, false);
        assert!(err.is_none(), "{compression:?} reads to the end: {err:?}");
        assert_eq!(stats.messages_per_topic, zstd_stats.messages_per_topic, "{compression:?}: same messages");
        assert!(bytes.len() > zstd.len(), "{compression:?} is larger than zstd");
        for m in &messages {
            check_message(m);
        }
    }
}

#[test]
fn recording_off_creates_no_recorder_and_no_file() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("run.mcap");
    let off = RecordConfig { every: 0, ..RecordConfig::default() };
    assert!(Recorder::create_if_enabled(&path, &off, &scene()).expect("valid").is_none(), "no recorder");
    assert!(!path.exists(), "no file");
    let err = Recorder::create(&path, &off, &scene()).expect_err("create refuses every = 0");
    assert!(matches!(err, RecordError::InvalidConfig { field: "RecordConfig::every", .. }), "{err}");
    let bad = RecordConfig { chunk_bytes: 0, ..RecordConfig::default() };
    let err = Recorder::create_if_enabled(&path, &bad, &scene()).expect_err("invalid config");
    assert!(err.to_string().contains("chunk_bytes = 0"), "names field and value: {err}");
}

#[test]
fn bad_inputs_are_clear_errors_and_never_panics() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("run.mcap");

    let mut bad_scene = scene();
    bad_scene.segments[2][1] = f64::NAN;
    let err = Recorder::create(&path, &RecordConfig::default(), &bad_scene).expect_err("NaN wall");
    assert!(err.to_string().contains("segments[2][1]"), "names the value: {err}");
    let mut bad_scene = scene();
    bad_scene.sonars[4].rays = 0;
    let err = Recorder::create(&path, &RecordConfig::default(), &bad_scene).expect_err("no rays");
    assert!(err.to_string().contains("sonars[4].rays"), "names the sonar: {err}");

    let mut rec = Recorder::create(&path, &RecordConfig::default(), &scene()).expect("create");
    let mut st = step(0);
    st.pose[2] = f64::INFINITY;
    let err = rec.record_step(&st.record()).expect_err("non-finite pose");
    assert!(err.to_string().contains("pose[2]"), "{err}");
    let mut st = step(1);
    st.ranges.pop();
    let err = rec.record_step(&st.record()).expect_err("short ranges");
    assert!(err.to_string().contains("39 values") && err.to_string().contains("40 rays"), "{err}");
    for (bad, what) in [(f64::NAN, "NaN"), (f64::NEG_INFINITY, "-inf"), (-0.5, "-0.5")] {
        let mut st = step(2);
        st.ranges[7] = bad;
        let err = rec.record_step(&st.record()).expect_err("not a range");
        assert!(err.to_string().contains("ray_ranges[7]") && err.to_string().contains(what), "{err}");
    }
    let err =
        rec.record_recovery(2, &[[1.0, 1.0, 0.0], [f64::NAN, 1.0, 0.0]]).expect_err("NaN recovery pose");
    assert!(err.to_string().contains("recovery poses[1][0]"), "{err}");
    let err = rec.record_metrics(0, &"not a row").expect_err("a string row");
    assert!(err.to_string().contains("not a JSON object"), "{err}");

    // The agent's own numbers may be anything: non-finite ones are logged as null.
    let mut st = step(3);
    st.q_row = vec![f64::NAN, 0.5, f64::NEG_INFINITY];
    st.td_error = Some(f64::NAN);
    st.reward = f64::NAN;
    st.x[0] = f64::INFINITY;
    st.readings[1] = f64::NAN;
    assert!(rec.record_step(&st.record()).expect("agent NaNs are recorded"), "recorded");
    // Steps out of order and events far in the past still get increasing times.
    rec.record_step(&step(1).record()).expect("an earlier step");
    rec.record_event(&Event { step: 0, kind: EventKind::ExternalReset { moves: 1 }, detail: String::new() })
        .expect("event");
    rec.record_metrics(0, &serde_json::json!({ "coverage": f64::NAN })).expect("NaN metric");
    let err = rec.record_metrics(1, &serde_json::json!({ "distance_m": 1.0 })).expect_err("other fields");
    assert!(err.to_string().contains("`coverage`"), "names the missing field: {err}");
    let stats = rec.finish().expect("finish");
    assert_eq!(stats.recorded_steps, 2, "only the valid steps");
    assert_eq!(
        stats.messages_per_topic["/tf"],
        8 + 2 + 8,
        "mounts, two step poses, mounts with the final path"
    );

    let bytes = std::fs::read(&path).expect("read");
    let (messages, err) = read_messages(&bytes, false);
    assert!(err.is_none(), "{err:?}");
    assert_strictly_increasing_per_topic(&messages);
    let agent = messages.iter().find(|m| m.topic == "/agent").expect("agent step").json();
    assert_eq!(agent["q_row"], serde_json::json!([null, 0.5, null]), "non-finite Q as null");
    assert!(agent["td_error"].is_null() && agent["reward"].is_null(), "NaN as null");
    assert!(agent["x"][0].is_null() && agent["readings_m"][1].is_null(), "non-finite inputs as null");
    let metrics = messages.iter().find(|m| m.topic == "/metrics").expect("metrics").json();
    assert!(metrics["coverage"].is_null(), "NaN metric as null");
}

#[test]
fn an_empty_scene_and_no_steps_still_make_a_valid_file() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("run.mcap");
    let rec = Recorder::create(&path, &RecordConfig::default(), &sonarq_record::SceneInfo::default())
        .expect("create");
    let stats = rec.finish().expect("finish");
    assert_eq!(stats.messages, 1, "just /world");
    let bytes = std::fs::read(&path).expect("read");
    let (messages, err) = read_messages(&bytes, false);
    assert!(err.is_none(), "{err:?}");
    assert_eq!(messages.len(), 1, "/world");
    let world: SceneUpdate = messages[0].decode();
    assert!(world.entities.is_empty(), "nothing to draw");
}

#[test]
fn dropping_without_finish_still_writes_a_complete_file() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("run.mcap");
    {
        let mut rec = Recorder::create(&path, &RecordConfig::default(), &scene()).expect("create");
        for s in 0..20 {
            rec.record_step(&step(s).record()).expect("step");
        }
    }
    let bytes = std::fs::read(&path).expect("read");
    let (messages, err) = read_messages(&bytes, false);
    assert!(err.is_none(), "drop finished the file: {err:?}");
    assert!(mcap::Summary::read(&bytes).expect("summary").is_some(), "has a summary");
    assert_eq!(agent_steps(&messages).len(), 20, "all steps");
    assert_eq!(
        messages.iter().filter(|m| m.topic == "/robot/path").count(),
        1,
        "the unsent path is written at finish"
    );
}

#[test]
fn single_ray_sonars_give_a_two_point_scan() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("run.mcap");
    let mut sc = scene();
    for s in &mut sc.sonars {
        s.rays = 1;
        s.beam_width_rad = 0.0;
    }
    let mut rec = Recorder::create(&path, &RecordConfig::default(), &sc).expect("create");
    let st = step(1);
    let mut record = st.record();
    record.ray_ranges = &st.ranges[..8];
    rec.record_step(&record).expect("step");
    rec.finish().expect("finish");
    let (messages, _) = read_messages(&std::fs::read(&path).expect("read"), false);
    let scan: LaserScan = messages.iter().find(|m| m.topic == "/sonar/0").expect("scan").decode();
    assert_eq!(scan.ranges.len(), 2, "Foxglove divides by n − 1: one ray is sent twice");
    assert_eq!(scan.ranges[0], scan.ranges[1], "the same reading at both cone edges");
}

/// Bytes per recorded step at the default density with the paper's 8 sonars × 5 rays.
/// Run with `--nocapture` to see the figure.
#[test]
fn bytes_per_recorded_step_at_default_density() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("run.mcap");
    let steps = 5000;
    let mut rec = Recorder::create(&path, &RecordConfig::default(), &scene()).expect("create");
    for s in 0..steps {
        let mut st = step(s);
        // Ranges as the simulator gives them: mostly smooth with the motion, some with no echo.
        for (j, r) in st.ranges.iter_mut().enumerate() {
            let smooth = 2.5 + 2.0 * ((s as f64) * 0.02 + j as f64).sin();
            *r = if j % 7 == 0 { f64::INFINITY } else { smooth + 0.01 * common::unit(s * 100 + j as u64) };
        }
        rec.record_step(&st.record()).expect("step");
        if (s + 1) % 1000 == 0 {
            rec.record_metrics(s, &serde_json::json!({ "end_step": s + 1 })).expect("metrics");
        }
    }
    let stats = rec.finish().expect("finish");
    let per_step = stats.bytes as f64 / steps as f64;
    eprintln!(
        "bytes per recorded step (default density, 8 sonars × 5 rays, zstd, 256 KiB chunks): {per_step:.0} \
         ({} bytes, {} messages, {} chunks for {steps} steps)",
        stats.bytes, stats.messages, stats.chunks
    );
    assert!(per_step < 2000.0, "a 20k-step run stays in the tens of MB: {per_step:.0} B/step");
}

#[test]
fn unrecorded_steps_need_only_a_pose_and_still_extend_the_path() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("run.mcap");
    let config = RecordConfig { every: 10, path_every: 2, ..RecordConfig::default() };
    let mut rec = Recorder::create(&path, &config, &scene()).expect("create");
    for s in 0..20 {
        let st = step(s);
        let mut record = st.record();
        if s % 10 != 0 {
            (record.ray_ranges, record.readings_m, record.x) = (&[], &[], &[]);
        }
        assert_eq!(rec.record_step(&record).expect("step"), s % 10 == 0, "recorded iff a multiple of 10");
    }
    let stats = rec.finish().expect("finish");
    assert_eq!(stats.recorded_steps, 2, "steps 0 and 10");
    let (messages, _) = read_messages(&std::fs::read(&path).expect("read"), false);
    let last: SceneUpdate = messages.iter().rfind(|m| m.topic == "/robot/path").expect("a path").decode();
    assert_eq!(last.entities[0].lines[0].points.len(), 20, "every step's position, recorded or not");
}

#[test]
fn movers_are_logged_on_their_own_topic_each_recorded_step() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("run.mcap");
    let mut scene = scene();
    scene.movers = vec![
        sonarq_record::MoverOutline::Circle { radius_m: 0.3 },
        sonarq_record::MoverOutline::Box { size_m: [0.6, 0.4] },
    ];
    let config = RecordConfig { every: 2, ..RecordConfig::default() };
    let mut rec = Recorder::create(&path, &config, &scene).expect("create");
    for s in 0..10 {
        let st = step(s);
        let x = 1.0 + 0.1 * s as f64;
        let centres = [[x, 2.0], [5.0, x]];
        rec.record_step(&sonarq_record::StepRecord { movers: &centres, ..st.record() }).expect("step");
    }
    let wrong = rec.record_step(&sonarq_record::StepRecord { movers: &[[1.0, 1.0]], ..step(10).record() });
    assert!(
        wrong.is_err_and(|e| e.to_string().contains("the scene has 2 movers")),
        "one centre for two movers"
    );
    let stats = rec.finish().expect("finish");
    assert_eq!(stats.messages_per_topic["/movers"], 5, "every second step of ten");
    let bytes = std::fs::read(&path).expect("read");
    let (messages, err) = read_messages(&bytes, false);
    assert!(err.is_none(), "{err:?}");
    let last: SceneUpdate = messages.iter().rfind(|m| m.topic == "/movers").expect("a mover update").decode();
    let e = &last.entities[0];
    assert_eq!((e.cylinders.len(), e.cubes.len()), (1, 1));
    let p = e.cylinders[0].pose.and_then(|p| p.position).expect("position");
    assert!((p.x - 1.8).abs() < 1e-3 && (p.y - 2.0).abs() < 1e-12, "step 8's centre: {p:?}");
}
