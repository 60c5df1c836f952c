//! `run.mcap` read back with the `mcap` crate: schemas, Foxglove fields, counts, times.

pub mod common;

use std::collections::BTreeMap;

use common::{RAYS, ReadMessage, assert_strictly_increasing_per_topic, counts, read_messages, scene, step};
use serde_json::Value;
use sonarq_record::{
    Compression, Event, EventKind, RecordConfig, RecordError, RecordStats, Recorder, WindowMetrics, schemas,
};

const STEPS: u64 = 300;
const WINDOW: u64 = 100;

/// Records `STEPS` fixture steps with events and window metrics; returns the stats and the file.
fn record(config: &RecordConfig) -> (RecordStats, Vec<u8>) {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("run.mcap");
    let mut rec = Recorder::create(&path, config, &scene()).expect("create");
    for s in 0..STEPS {
        let st = step(s);
        rec.record_step(&st.record()).expect("record step");
        if st.reward < 0.0 {
            let failure = Event {
                step: s,
                kind: EventKind::Failure { bumped: true, danger: false },
                message: String::new(),
            };
            rec.record_event(&failure).expect("failure event");
            // Same step, same channel: must still get a later log time.
            rec.record_event(&Event {
                step: s,
                kind: EventKind::Recovery { moves: 3 },
                message: String::new(),
            })
            .expect("recovery event");
        }
        if s == 150 {
            rec.record_event(&Event { step: s, kind: EventKind::ExternalReset, message: "stuck".into() })
                .expect("reset event");
        }
        if (s + 1) % WINDOW == 0 {
            let metrics = WindowMetrics {
                window: s / WINDOW,
                end_step: s,
                steps: WINDOW,
                distance_m: 9.5,
                failures: 1,
                collisions: 1,
                danger_zone: 0,
                external_resets: u64::from(s == 199),
                mean_distance_between_failures_m: 9.5,
                coverage: 0.25,
            };
            rec.record_metrics(&metrics).expect("metrics");
        }
    }
    let stats = rec.finish().expect("finish");
    let bytes = std::fs::read(&path).expect("read back");
    (stats, bytes)
}

fn num(v: &Value, what: &str) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("{what} is a number: {v}"))
}

fn uint(v: &Value, what: &str) -> u64 {
    v.as_u64().unwrap_or_else(|| panic!("{what} is a non-negative integer: {v}"))
}

fn text<'a>(v: &'a Value, what: &str) -> &'a str {
    v.as_str().unwrap_or_else(|| panic!("{what} is a string: {v}"))
}

fn arr<'a>(v: &'a Value, what: &str) -> &'a Vec<Value> {
    v.as_array().unwrap_or_else(|| panic!("{what} is an array: {v}"))
}

fn check_time(m: &ReadMessage) {
    let t = &m.json["timestamp"];
    let sec = uint(&t["sec"], "timestamp.sec");
    let nsec = uint(&t["nsec"], "timestamp.nsec");
    assert!(nsec < 1_000_000_000, "nsec below 1e9");
    assert_eq!(sec * 1_000_000_000 + nsec, m.log_time, "{}: timestamp equals log time", m.topic);
}

fn check_xyz(v: &Value, what: &str) {
    for k in ["x", "y", "z"] {
        num(&v[k], &format!("{what}.{k}"));
    }
}

fn check_quaternion(v: &Value, what: &str) {
    let n: f64 = ["x", "y", "z", "w"].iter().map(|k| num(&v[*k], &format!("{what}.{k}")).powi(2)).sum();
    assert!((n - 1.0).abs() < 1e-5, "{what} is a unit quaternion: |q|² = {n}");
}

fn check_pose(v: &Value, what: &str) {
    check_xyz(&v["position"], &format!("{what}.position"));
    check_quaternion(&v["orientation"], &format!("{what}.orientation"));
}

fn check_color(v: &Value, what: &str) {
    for k in ["r", "g", "b", "a"] {
        let c = num(&v[k], &format!("{what}.{k}"));
        assert!((0.0..=1.0).contains(&c), "{what}.{k} in [0, 1]");
    }
}

fn check_scene_update(m: &ReadMessage) -> Vec<(String, u64, usize)> {
    arr(&m.json["deletions"], "deletions");
    let mut lines = Vec::new();
    for e in arr(&m.json["entities"], "entities") {
        let t = &e["timestamp"];
        assert_eq!(
            uint(&t["sec"], "sec") * 1_000_000_000 + uint(&t["nsec"], "nsec"),
            m.log_time,
            "entity time"
        );
        text(&e["frame_id"], "entity.frame_id");
        let id = text(&e["id"], "entity.id").to_owned();
        uint(&e["lifetime"]["sec"], "lifetime.sec");
        uint(&e["lifetime"]["nsec"], "lifetime.nsec");
        assert!(e["frame_locked"].is_boolean(), "frame_locked is a bool");
        for list in ["metadata", "arrows", "cubes", "spheres", "cylinders", "triangles", "texts", "models"] {
            arr(&e[list], list);
        }
        for l in arr(&e["lines"], "lines") {
            let kind = uint(&l["type"], "line.type");
            assert!(kind <= 2, "LineType is 0, 1 or 2");
            check_pose(&l["pose"], "line.pose");
            assert!(num(&l["thickness"], "thickness") > 0.0, "visible lines");
            assert!(l["scale_invariant"].is_boolean(), "scale_invariant is a bool");
            let points = arr(&l["points"], "points");
            for p in points {
                check_xyz(p, "point");
            }
            check_color(&l["color"], "line.color");
            arr(&l["colors"], "colors");
            arr(&l["indices"], "indices");
            lines.push((id.clone(), kind, points.len()));
        }
    }
    lines
}

fn check_message(m: &ReadMessage) {
    assert_eq!(m.schema_encoding, "jsonschema", "{}: schema encoding", m.topic);
    assert_eq!(m.message_encoding, "json", "{}: message encoding", m.topic);
    assert_eq!(m.publish_time, m.log_time, "{}: publish time", m.topic);
    let schema: Value = serde_json::from_slice(&m.schema_data).expect("schema is JSON");
    assert_eq!(schema["title"], m.schema_name.as_str(), "{}: schema title is its name", m.topic);
    assert_eq!(Some(schema), schemas::schema_json(&m.schema_name), "{}: the published schema text", m.topic);
    let obj = m.json.as_object().expect("message is a JSON object");
    let schema = schemas::schema_json(&m.schema_name).expect("known schema");
    for field in arr(&schema["required"], "required") {
        let field = text(field, "field");
        assert!(obj.contains_key(field), "{}: {} has field {field}", m.topic, m.schema_name);
    }

    let topic = m.topic.as_str();
    match m.schema_name.as_str() {
        "foxglove.FrameTransform" => {
            assert_eq!(topic, "/tf");
            check_time(m);
            let parent = text(&m.json["parent_frame_id"], "parent_frame_id");
            let child = text(&m.json["child_frame_id"], "child_frame_id");
            assert!(
                (parent, child) == ("world", "robot") || (parent == "robot" && child.starts_with("sonar_")),
                "frames {parent} → {child}"
            );
            check_xyz(&m.json["translation"], "translation");
            check_quaternion(&m.json["rotation"], "rotation");
        }
        "foxglove.LaserScan" => {
            check_time(m);
            let i = topic.strip_prefix("/sonar/").expect("scans are on /sonar/<i>");
            assert_eq!(text(&m.json["frame_id"], "frame_id"), format!("sonar_{i}"), "scan frame");
            check_pose(&m.json["pose"], "scan.pose");
            let (start, end) = (num(&m.json["start_angle"], "start"), num(&m.json["end_angle"], "end"));
            assert!(
                (start + 7.5f64.to_radians()).abs() < 1e-12 && (end - 7.5f64.to_radians()).abs() < 1e-12,
                "∓beam/2"
            );
            let ranges = arr(&m.json["ranges"], "ranges");
            assert_eq!(ranges.len(), RAYS, "one range per ray");
            for r in ranges {
                assert!((0.0..=5.0).contains(&num(r, "range")), "range within the sonar's reach");
            }
            arr(&m.json["intensities"], "intensities");
        }
        "foxglove.SceneUpdate" => {
            assert!(topic == "/world" || topic == "/robot/path", "{topic}");
            let lines = check_scene_update(m);
            if topic == "/world" {
                assert_eq!(m.log_time, 0, "the world is at t = 0");
                assert!(lines.contains(&("walls".into(), 2, 8)), "4 walls as a LINE_LIST: {lines:?}");
                assert!(lines.contains(&("robot".into(), 1, 8)), "the footprint as a LINE_LOOP: {lines:?}");
            } else {
                assert!(
                    matches!(lines.as_slice(), [(id, 0, n)] if id == "path" && *n >= 2),
                    "path LINE_STRIP: {lines:?}"
                );
            }
        }
        "foxglove.Log" => {
            assert_eq!(topic, "/events");
            check_time(m);
            let level = uint(&m.json["level"], "level");
            assert!((1..=5).contains(&level), "level is DEBUG..FATAL");
            assert!(text(&m.json["message"], "message").starts_with("step "), "message says the step");
            text(&m.json["name"], "name");
            text(&m.json["file"], "file");
            uint(&m.json["line"], "line");
        }
        "sonarq.AgentStep" => {
            assert_eq!(topic, "/agent");
            check_time(m);
            let s = uint(&m.json["step"], "step");
            let want = step(s);
            assert_eq!(uint(&m.json["cluster"], "cluster"), want.cluster as u64, "cluster");
            assert_eq!(uint(&m.json["action"], "action"), want.action as u64, "action");
            match want.td_error {
                None => assert!(m.json["td_error"].is_null(), "no update: null TD error"),
                Some(d) => assert_eq!(num(&m.json["td_error"], "td_error"), d, "TD error exact"),
            }
            let q: Vec<f64> = arr(&m.json["q_row"], "q_row").iter().map(|v| num(v, "q")).collect();
            assert_eq!(q, want.q_row, "Q row stored exactly");
            assert_eq!(num(&m.json["reward"], "reward"), want.reward, "reward");
        }
        "sonarq.WindowMetrics" => {
            assert_eq!(topic, "/metrics");
            check_time(m);
            for k in
                ["window", "end_step", "steps", "failures", "collisions", "danger_zone", "external_resets"]
            {
                uint(&m.json[k], k);
            }
            for k in ["distance_m", "mean_distance_between_failures_m", "coverage"] {
                num(&m.json[k], k);
            }
        }
        other => panic!("unexpected schema {other} on {topic}"),
    }
}

#[test]
fn every_topic_reads_back_with_foxglove_schemas_and_fields() {
    let config = RecordConfig::default();
    let (stats, bytes) = record(&config);
    let (messages, err) = read_messages(&bytes, false);
    assert!(err.is_none(), "a finished file reads to the end: {err:?}");
    let summary =
        mcap::Summary::read(&bytes).expect("summary parses").expect("a finished file has a summary");
    assert_eq!(summary.chunk_indexes.len() as u64, stats.chunks, "chunk count");
    assert!(stats.chunks >= 3, "flushed at each of the 3 windows: {} chunks", stats.chunks);
    assert_eq!(stats.bytes, bytes.len() as u64, "stats.bytes is the file size");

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
        STEPS + 8 + 8 * path_updates,
        "world→robot per step, the 8 mounts at start and per path"
    );
    for i in 0..8 {
        assert_eq!(expect(&format!("/sonar/{i}")), STEPS, "/sonar/{i} per step");
    }
    assert_eq!(expect("/agent"), STEPS, "/agent per step");
    assert_eq!(expect("/robot/path"), path_updates, "/robot/path every 50 recorded steps");
    assert_eq!(expect("/events"), 2 * failures + 1, "failure + recovery each, one reset");
    assert_eq!(expect("/metrics"), STEPS / WINDOW, "one per window");

    // Simulated time: step s at (s + 1) × 100 ms.
    let agent_times: Vec<u64> = messages.iter().filter(|m| m.topic == "/agent").map(|m| m.log_time).collect();
    assert_eq!(agent_times.first(), Some(&100_000_000), "step 0 at 0.1 s");
    assert_eq!(agent_times.last(), Some(&(STEPS * 100_000_000)), "last step at 30 s");

    // The pose is the one given, to 0.1 mm.
    let tf: Vec<&ReadMessage> =
        messages.iter().filter(|m| m.topic == "/tf" && m.json["child_frame_id"] == "robot").collect();
    for (s, m) in tf.iter().enumerate() {
        let want = step(s as u64).pose;
        let got = [num(&m.json["translation"]["x"], "x"), num(&m.json["translation"]["y"], "y")];
        assert!((got[0] - want[0]).abs() <= 5e-5 && (got[1] - want[1]).abs() <= 5e-5, "pose of step {s}");
        let yaw = 2.0 * num(&m.json["rotation"]["z"], "z").atan2(num(&m.json["rotation"]["w"], "w"));
        let d = (yaw - want[2]).rem_euclid(std::f64::consts::TAU);
        assert!(d.min(std::f64::consts::TAU - d) < 1e-5, "heading of step {s}");
    }

    // Scan ranges are the given ones, to 0.1 mm, in ray order.
    let scan = messages.iter().find(|m| m.topic == "/sonar/3").expect("a scan");
    let got: Vec<f64> = arr(&scan.json["ranges"], "ranges").iter().map(|v| num(v, "r")).collect();
    let want = &step(0).ranges[3 * RAYS..4 * RAYS];
    for (g, w) in got.iter().zip(want) {
        assert!((g - w).abs() <= 5e-5, "range {g} vs {w}");
    }

    // Static sensor mounts: sonar_0 is the leftmost, at +90°.
    let mount = messages.iter().find(|m| m.json["child_frame_id"] == "sonar_0").expect("mount of sonar 0");
    assert!(mount.log_time < 100, "mounts at the start");
    assert!((num(&mount.json["translation"]["y"], "y") - 0.130).abs() < 1e-12, "sonar_0 mount y");
    assert!((num(&mount.json["rotation"]["z"], "z") - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-9, "+90°");
}

#[test]
fn events_have_foxglove_log_levels_and_messages() {
    let (_, bytes) = record(&RecordConfig::default());
    let (messages, _) = read_messages(&bytes, false);
    let events: Vec<&ReadMessage> = messages.iter().filter(|m| m.topic == "/events").collect();
    let levels: BTreeMap<String, u64> = events
        .iter()
        .map(|m| {
            (m.json["name"].as_str().unwrap_or_default().to_owned(), m.json["level"].as_u64().unwrap_or(0))
        })
        .collect();
    assert_eq!(levels.get("failure"), Some(&3), "failures are WARNING");
    assert_eq!(levels.get("recovery"), Some(&2), "recoveries are INFO");
    assert_eq!(levels.get("external_reset"), Some(&4), "external resets are ERROR");
    let reset = events.iter().find(|m| m.json["name"] == "external_reset").expect("a reset");
    assert_eq!(reset.json["message"], "step 150: stuck", "the caller's text, prefixed with the step");
    let failure = events.iter().find(|m| m.json["name"] == "failure").expect("a failure");
    assert!(failure.json["message"].as_str().is_some_and(|s| s.ends_with("failure: bumper")), "default text");
}

#[test]
fn every_k_records_only_multiples_of_k_and_still_logs_events_and_metrics() {
    let config = RecordConfig { every: 10, path_every: 5, ..RecordConfig::default() };
    let (stats, bytes) = record(&config);
    let (messages, err) = read_messages(&bytes, false);
    assert!(err.is_none(), "reads to the end: {err:?}");
    assert_strictly_increasing_per_topic(&messages);
    assert_eq!(stats.recorded_steps, STEPS / 10, "every 10th step");
    let steps: Vec<u64> =
        messages.iter().filter(|m| m.topic == "/agent").filter_map(|m| m.json["step"].as_u64()).collect();
    assert_eq!(steps, (0..STEPS).step_by(10).collect::<Vec<_>>(), "steps 0, 10, 20, …");
    assert_eq!(stats.messages_per_topic["/metrics"], 3, "metrics whatever the density");
    assert!(stats.messages_per_topic["/events"] > 0, "events whatever the density");
    // The path still has every step: 5 recorded steps = 50 steps between updates.
    let path = messages.iter().find(|m| m.topic == "/robot/path").expect("a path");
    let points = path.json["entities"][0]["lines"][0]["points"].as_array().map_or(0, Vec::len);
    assert_eq!(points, 41, "steps 0..=40 at the first update (recorded steps 0, 10, 20, 30, 40)");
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
    let mut st = step(2);
    st.ranges[7] = f64::NAN;
    let err = rec.record_step(&st.record()).expect_err("NaN range");
    assert!(err.to_string().contains("ray_ranges[7]"), "{err}");

    // The agent's own numbers may be anything: non-finite ones are logged as null.
    let mut st = step(3);
    st.q_row = vec![f64::NAN, 0.5, f64::NEG_INFINITY];
    st.td_error = Some(f64::NAN);
    st.reward = f64::NAN;
    assert!(rec.record_step(&st.record()).expect("agent NaNs are recorded"), "recorded");
    // Steps out of order and events far in the past still get increasing times.
    rec.record_step(&step(1).record()).expect("an earlier step");
    rec.record_event(&Event { step: 0, kind: EventKind::ExternalReset, message: String::new() })
        .expect("event");
    rec.record_metrics(&WindowMetrics { coverage: f64::NAN, ..WindowMetrics::default() })
        .expect("NaN metric");
    let stats = rec.finish().expect("finish");
    assert_eq!(stats.recorded_steps, 2, "only the valid steps");

    let bytes = std::fs::read(&path).expect("read");
    let (messages, err) = read_messages(&bytes, false);
    assert!(err.is_none(), "{err:?}");
    assert_strictly_increasing_per_topic(&messages);
    let agent = messages.iter().find(|m| m.topic == "/agent").expect("agent step");
    assert_eq!(agent.json["q_row"], serde_json::json!([null, 0.5, null]), "non-finite Q as null");
    assert!(agent.json["td_error"].is_null() && agent.json["reward"].is_null(), "NaN as null");
    let metrics = messages.iter().find(|m| m.topic == "/metrics").expect("metrics");
    assert!(metrics.json["coverage"].is_null(), "NaN metric as null");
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
    assert_eq!(messages[0].json["entities"], serde_json::json!([]), "nothing to draw");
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
    assert_eq!(messages.iter().filter(|m| m.topic == "/agent").count(), 20, "all steps");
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
    }
    let mut rec = Recorder::create(&path, &RecordConfig::default(), &sc).expect("create");
    let st = step(0);
    let mut record = st.record();
    record.ray_ranges = &st.ranges[..8];
    rec.record_step(&record).expect("step");
    rec.finish().expect("finish");
    let (messages, _) = read_messages(&std::fs::read(&path).expect("read"), false);
    let scan = messages.iter().find(|m| m.topic == "/sonar/0").expect("scan");
    let ranges = scan.json["ranges"].as_array().expect("ranges");
    assert_eq!(ranges.len(), 2, "Foxglove divides by n − 1: one ray is sent twice");
    assert_eq!(ranges[0], ranges[1], "the same reading at both cone edges");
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
        // Ranges as the simulator gives them: mostly smooth with the motion, some max range.
        for (j, r) in st.ranges.iter_mut().enumerate() {
            let smooth = 2.5 + 2.0 * ((s as f64) * 0.02 + j as f64).sin();
            *r = if j % 7 == 0 { 5.0 } else { smooth + 0.01 * common::unit(s * 100 + j as u64) };
        }
        rec.record_step(&st.record()).expect("step");
        if (s + 1) % 1000 == 0 {
            rec.record_metrics(&WindowMetrics { end_step: s, ..WindowMetrics::default() }).expect("metrics");
        }
    }
    let stats = rec.finish().expect("finish");
    let per_step = stats.bytes as f64 / steps as f64;
    eprintln!(
        "bytes per recorded step (default density, 8 sonars × 5 rays, zstd, 256 KiB chunks): {per_step:.0} \
         ({} bytes, {} messages, {} chunks for {steps} steps)",
        stats.bytes, stats.messages, stats.chunks
    );
    assert!(per_step < 1500.0, "a 20k-step run stays in the tens of MB: {per_step:.0} B/step");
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
            record.ray_ranges = &[];
        }
        assert_eq!(rec.record_step(&record).expect("step"), s % 10 == 0, "recorded iff a multiple of 10");
    }
    let stats = rec.finish().expect("finish");
    assert_eq!(stats.recorded_steps, 2, "steps 0 and 10");
    let (messages, _) = read_messages(&std::fs::read(&path).expect("read"), false);
    let last_path = messages.iter().rfind(|m| m.topic == "/robot/path").expect("a path");
    let points = last_path.json["entities"][0]["lines"][0]["points"].as_array().map_or(0, Vec::len);
    assert_eq!(points, 20, "every step's position, recorded or not");
}
