//! Issue 21: what users saw wrong in Foxglove — no-echo rays drawn as phantom walls at the
//! maximum range, sonars drawn as 5-point scans without cones, walls too thin and dark for the
//! dark theme, robot jumps after each failure (recovery moves not logged), event texts saying
//! the step twice — and what `/agent` and `/metrics` must carry.

pub mod common;

use common::{RAYS, ReadMessage, assert_strictly_increasing_per_topic, read_messages, scene, step};
use foxglove::messages::{FrameTransform, LaserScan, Log, SceneUpdate};
use serde::Serialize;
use serde_json::{Value, json};
use sonarq_record::{Event, EventKind, RecordConfig, RecordStats, Recorder};

/// Runs `body` on a fresh recorder and returns the stats and every message of the file.
fn recorded(body: impl FnOnce(&mut Recorder)) -> (RecordStats, Vec<ReadMessage>) {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("run.mcap");
    let mut rec = Recorder::create(&path, &RecordConfig::default(), &scene()).expect("create");
    body(&mut rec);
    let stats = rec.finish().expect("finish");
    let (messages, err) = read_messages(&std::fs::read(&path).expect("read"), false);
    assert!(err.is_none(), "reads to the end: {err:?}");
    assert_strictly_increasing_per_topic(&messages);
    (stats, messages)
}

fn on<'a>(messages: &'a [ReadMessage], topic: &'a str) -> impl Iterator<Item = &'a ReadMessage> {
    messages.iter().filter(move |m| m.topic == topic)
}

#[test]
fn no_echo_rays_are_nan_not_the_maximum_range() {
    let (_, messages) = recorded(|rec| {
        for s in 0..10 {
            rec.record_step(&step(s).record()).expect("step");
        }
    });
    let mut blind = 0;
    for s in 0..10 {
        let want = step(s).ranges;
        for i in 0..8 {
            let scan: LaserScan =
                on(&messages, &format!("/sonar/{i}")).nth(s as usize).expect("a scan").decode();
            for (j, (&got, &given)) in scan.ranges.iter().zip(&want[i * RAYS..(i + 1) * RAYS]).enumerate() {
                if given == f64::INFINITY {
                    assert!(got.is_nan(), "step {s} sonar {i} ray {j}: no echo is NaN, got {got}");
                    blind += 1;
                } else {
                    assert!(
                        (got - given).abs() <= 0.5 / 16_384.0,
                        "step {s} sonar {i} ray {j}: {got} vs {given}"
                    );
                }
            }
        }
    }
    assert!(blind >= 40, "the fixture has rays with no echo: {blind}");
}

#[test]
fn each_sonar_has_a_translucent_cone_to_its_nearest_echo() {
    let (stats, messages) = recorded(|rec| {
        for s in 0..10 {
            rec.record_step(&step(s).record()).expect("step");
        }
    });
    assert_eq!(stats.messages_per_topic["/sonar/cones"], 10, "one cone update per step");
    for (s, m) in on(&messages, "/sonar/cones").enumerate() {
        let update: SceneUpdate = m.decode();
        let ranges = step(s as u64).ranges;
        for (i, cone) in update.entities.iter().enumerate() {
            assert_eq!(cone.frame_id, format!("sonar_{i}"), "in the sonar's frame");
            assert!(!cone.frame_locked, "stays where it was sensed");
            let tri = &cone.triangles[0];
            let reach = tri.points.iter().map(|p| p.x.hypot(p.y)).fold(0.0, f64::max);
            let bearing = tri.points.iter().filter(|p| p.x.hypot(p.y) > 0.0).map(|p| p.y.atan2(p.x));
            let (lo, hi) = bearing.fold((f64::MAX, f64::MIN), |(lo, hi), b| (lo.min(b), hi.max(b)));
            // Vertices are stored to 2⁻¹⁰ m: at a 0.2 m reach that is a few mrad of bearing.
            let edge = 7.5f64.to_radians();
            assert!((lo + edge).abs() < 1e-2 && (hi - edge).abs() < 1e-2, "spans the beam: {lo} … {hi}");
            let color = tri.color.expect("colour");
            let nearest = ranges[i * RAYS..(i + 1) * RAYS]
                .iter()
                .copied()
                .filter(|r| r.is_finite())
                .fold(f64::MAX, f64::min);
            if nearest == f64::MAX {
                assert!((reach - 5.0).abs() < 1e-3, "step {s} sonar {i}: no echo, to the maximum range");
                assert!(
                    color.r == color.g && color.g == color.b && color.a < 0.2,
                    "no echo: faint grey {color:?}"
                );
            } else {
                assert!(
                    (reach - nearest).abs() < 1e-3,
                    "step {s} sonar {i}: to the nearest echo, {reach} vs {nearest}"
                );
                assert!(
                    color.b > color.r && color.a > 0.0 && color.a < 1.0,
                    "an echo: translucent blue {color:?}"
                );
            }
        }
    }
    // Sonar 7 has no echo on every 5th fixture step.
    let first: SceneUpdate = on(&messages, "/sonar/cones").next().expect("cones").decode();
    let grey = first.entities[7].triangles[0].color.expect("colour");
    assert!(grey.a < 0.2, "step 0, sonar 7: the no-echo cone");
}

#[test]
fn walls_are_thick_mid_tone_boxes_and_the_robot_an_outline() {
    let (_, messages) = recorded(|_| {});
    let world: SceneUpdate = on(&messages, "/world").next().expect("the world").decode();
    let walls = world.entities.iter().find(|e| e.id == "walls").expect("walls");
    assert_eq!((walls.frame_id.as_str(), walls.cubes.len()), ("world", 4), "one box per wall segment");
    for cube in &walls.cubes {
        let size = cube.size.expect("size");
        assert!(size.y >= 0.04 && size.z > 0.0, "thick and raised: {size:?}");
        let c = cube.color.expect("colour");
        let luminance = 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b;
        assert!((0.35..=0.7).contains(&luminance) && c.a == 1.0, "mid-tone, opaque: {c:?}");
    }
    let lengths: Vec<f64> = walls.cubes.iter().map(|c| c.size.expect("size").x).collect();
    assert!(lengths.iter().all(|&l| (l - 10.05).abs() < 1e-12), "10 m walls, corners closed: {lengths:?}");
    let robot = world.entities.iter().find(|e| e.id == "robot").expect("robot");
    assert!(robot.frame_locked && robot.frame_id == "robot", "follows the robot");
    assert_eq!(robot.lines[0].r#type, 1, "LINE_LOOP");
    assert_eq!(robot.lines[0].points.len(), 8, "the footprint");
}

#[test]
fn recovery_poses_are_on_tf_between_the_failing_step_and_the_next() {
    let poses = [[4.0, 5.0, 0.1], [3.9, 5.0, 0.4], [3.9, 5.1, 0.8], [3.95, 5.2, 1.2]];
    let (stats, messages) = recorded(|rec| {
        for s in 0..3 {
            rec.record_step(&step(s).record()).expect("step");
            if s == 1 {
                rec.record_recovery(s, &poses).expect("recovery poses");
            }
        }
    });
    let robot: Vec<(u64, FrameTransform)> = on(&messages, "/tf")
        .map(|m| (m.log_time, m.decode::<FrameTransform>()))
        .filter(|(_, tf)| tf.child_frame_id == "robot")
        .collect();
    let times: Vec<u64> = robot.iter().map(|(t, _)| *t).collect();
    let dt = 100_000_000;
    assert_eq!(
        times,
        vec![
            dt,
            2 * dt,
            2 * dt + dt / 5,
            2 * dt + 2 * dt / 5,
            2 * dt + 3 * dt / 5,
            2 * dt + 4 * dt / 5,
            3 * dt
        ],
        "steps 0 and 1, four recovery poses in between steps 1 and 2, then step 2"
    );
    for ((_, tf), want) in robot[2..6].iter().zip(&poses) {
        let p = tf.translation.expect("translation");
        let q = tf.rotation.expect("rotation");
        assert!((p.x - want[0]).abs() < 1e-4 && (p.y - want[1]).abs() < 1e-4, "position {p:?} vs {want:?}");
        assert!((2.0 * q.z.atan2(q.w) - want[2]).abs() < 1e-5, "heading");
    }
    // The path shows the recovery too: 3 steps and 4 moves.
    let path: SceneUpdate = on(&messages, "/robot/path").last().expect("the path at finish").decode();
    assert_eq!(path.entities[0].lines[0].points.len(), 7, "steps and recovery moves");
    assert_eq!(stats.messages_per_topic["/tf"], 8 + 3 + 4 + 8, "mounts, steps, moves, mounts with the path");
}

#[test]
fn many_recovery_moves_in_one_step_still_get_strictly_increasing_times() {
    let poses: Vec<[f64; 3]> = (0..200).map(|k| [1.0 + 0.001 * f64::from(k), 1.0, 0.0]).collect();
    let (_, messages) = recorded(|rec| {
        rec.record_step(&step(0).record()).expect("step");
        rec.record_recovery(0, &poses).expect("recovery poses");
        rec.record_recovery(0, &poses[..2]).expect("a second recovery for the same step");
        rec.record_step(&step(1).record()).expect("step");
    });
    let times: Vec<u64> = on(&messages, "/tf").map(|m| m.log_time).collect();
    assert!(times.windows(2).all(|w| w[0] < w[1]), "strictly increasing");
    assert_eq!(times.len(), 8 + 2 + 202 + 8, "mounts, every pose, mounts with the final path");
}

#[test]
fn event_texts_say_each_thing_once() {
    let (_, messages) = recorded(|rec| {
        let events = [
            (EventKind::Failure { bumped: true, danger: false }, ""),
            (EventKind::Recovery { moves: 3 }, ""),
            (EventKind::Failure { bumped: false, danger: true }, ""),
            (EventKind::ExternalReset { moves: 40 }, "no free move"),
        ];
        for (kind, detail) in events {
            rec.record_event(&Event { step: 140, kind, detail: detail.into() }).expect("event");
        }
    });
    let logs: Vec<(i32, String, String)> = on(&messages, "/events")
        .map(ReadMessage::decode::<Log>)
        .map(|l| (l.level, l.name, l.message))
        .collect();
    let want = [
        (3, "failure", "step 140: failure: bumper"),
        (2, "recovery", "step 140: recovered after 3 moves"),
        (3, "failure", "step 140: failure: danger zone"),
        (
            4,
            "external_reset",
            "step 140: recovery gave up after 40 moves: placed at a random free pose; no free move",
        ),
    ];
    let want: Vec<(i32, String, String)> =
        want.iter().map(|&(l, n, t)| (l, n.to_owned(), t.to_owned())).collect();
    assert_eq!(logs, want, "levels, names and texts");
    for (_, _, text) in &logs {
        assert_eq!(text.matches("140").count(), 1, "the step once: {text}");
        assert!(text.matches("failure").count() <= 1, "the kind once: {text}");
    }
}

#[test]
fn agent_steps_carry_the_readings_and_the_coded_input() {
    let (_, messages) = recorded(|rec| {
        for s in 0..5 {
            rec.record_step(&step(s).record()).expect("step");
        }
    });
    for (s, m) in on(&messages, "/agent").enumerate() {
        let json = m.json();
        let want = step(s as u64);
        let x: Vec<f64> = json["x"].as_array().expect("x").iter().filter_map(Value::as_f64).collect();
        assert_eq!(x, want.x, "step {s}: the coded input, exactly");
        let readings: Vec<f64> =
            json["readings_m"].as_array().expect("readings").iter().filter_map(Value::as_f64).collect();
        assert_eq!(readings.len(), 8, "one reading per sonar");
        for (got, given) in readings.iter().zip(&want.readings) {
            assert!((got - given).abs() <= 5e-5, "step {s}: reading {got} vs {given}, to 0.1 mm");
        }
    }
    let schema: Value =
        serde_json::from_slice(&on(&messages, "/agent").next().expect("agent").schema_data).expect("JSON");
    for field in ["x", "readings_m"] {
        assert!(
            schema["required"].as_array().expect("required").contains(&json!(field)),
            "{field} is required"
        );
        assert_eq!(schema["properties"][field]["type"], "array", "{field} is an array");
    }
}

#[test]
fn metrics_take_any_row_and_derive_a_schema_of_its_fields() {
    #[derive(Serialize)]
    struct Figures {
        failures: u64,
        distance_m: f64,
    }
    #[derive(Serialize)]
    struct WindowRow {
        window: u64,
        end_step: u64,
        failures_per_100m: f64,
        #[serde(flatten)]
        figures: Figures,
    }
    let (stats, messages) = recorded(|rec| {
        for w in 0..3u64 {
            let row = WindowRow {
                window: w,
                end_step: 100 * (w + 1),
                failures_per_100m: if w == 1 { f64::NAN } else { 2.5 },
                figures: Figures { failures: w, distance_m: 40.0 },
            };
            rec.record_metrics(100 * (w + 1) - 1, &row).expect("metrics");
        }
    });
    assert_eq!(stats.messages_per_topic["/metrics"], 3, "one per window");
    assert!(stats.chunks >= 3, "flushed after every window");
    let rows: Vec<&ReadMessage> = on(&messages, "/metrics").collect();
    let schema: Value = serde_json::from_slice(&rows[0].schema_data).expect("JSON schema");
    assert_eq!(schema["title"], "sonarq.WindowMetrics");
    let types: Vec<(String, Value)> = ["window", "end_step", "failures_per_100m", "failures", "distance_m"]
        .iter()
        .map(|k| ((*k).to_owned(), schema["properties"][k]["type"].clone()))
        .collect();
    assert_eq!(
        types,
        vec![
            ("window".into(), json!("integer")),
            ("end_step".into(), json!("integer")),
            ("failures_per_100m".into(), json!(["number", "null"])),
            ("failures".into(), json!("integer")),
            ("distance_m".into(), json!(["number", "null"])),
        ],
        "each field typed as the row's JSON had it, flattened fields included"
    );
    let second = rows[1].json();
    assert_eq!(second["window"], 1);
    assert!(second["failures_per_100m"].is_null(), "NaN as null");
    assert_eq!(second["distance_m"], 40.0);
    assert_eq!(
        rows.iter().map(|m| m.log_time).collect::<Vec<_>>(),
        [1, 2, 3].map(|k| k * 10_000_000_000),
        "at each window's last step"
    );
}
