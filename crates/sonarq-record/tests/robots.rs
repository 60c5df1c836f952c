//! The other robots of a run of several in `run.mcap`: each its own `robot_<i>` frame on `/tf`
//! every recorded step, outlines once on `/robots`, and clear errors on bad poses.

pub mod common;

use common::{counts, read_messages, scene, step};
use foxglove::Decode;
use foxglove::messages::{FrameTransform, SceneUpdate};
use sonarq_record::{RecordConfig, Recorder};

#[test]
fn every_other_robot_is_its_own_frame_moved_every_recorded_step_and_drawn_once() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("run.mcap");
    let config = RecordConfig { every: 2, ..RecordConfig::default() };
    let mut rec = Recorder::create(&path, &config, &scene()).expect("create");
    for s in 0..10 {
        rec.record_step(&step(s).record()).expect("step");
        let x = 0.1 * s as f64;
        rec.record_robots(s, &[[x, 1.0, 0.0], [x, 2.0, 1.5]]).expect("robots");
    }
    let err = rec.record_robots(10, &[[0.0, 0.0, 0.0]]).expect_err("the robot count is fixed").to_string();
    assert!(err.contains("robot poses") && err.contains("has 1 robots, the log drew 2"), "{err}");
    let err = rec.record_robots(11, &[[f64::NAN, 0.0, 0.0], [0.0, 0.0, 0.0]]).expect_err("NaN").to_string();
    assert!(err.contains("robot poses[0]"), "{err}");
    rec.finish().expect("finish");
    let (messages, problem) = read_messages(&std::fs::read(&path).expect("read"), false);
    assert!(problem.is_none(), "{problem:?}");
    assert_eq!(counts(&messages).get("/robots"), Some(&1), "the outlines once");
    let robots = messages.iter().find(|m| m.topic == "/robots").expect("/robots");
    let update = SceneUpdate::decode(robots.data.as_slice()).expect("a SceneUpdate");
    let frames: Vec<&str> = update.entities.iter().map(|e| e.frame_id.as_str()).collect();
    assert_eq!(frames, ["robot_1", "robot_2"]);
    let moved: Vec<(String, f64)> = messages
        .iter()
        .filter(|m| m.topic == "/tf")
        .map(|m| FrameTransform::decode(m.data.as_slice()).expect("a FrameTransform"))
        .filter(|t| t.child_frame_id == "robot_2")
        .map(|t| (t.parent_frame_id, t.translation.map_or(f64::NAN, |v| v.x)))
        .collect();
    let xs: Vec<f64> = moved.iter().map(|(_, x)| (x * 10.0).round() / 10.0).collect();
    assert_eq!(xs, [0.0, 0.2, 0.4, 0.6, 0.8], "steps 0, 2, 4, 6, 8 (every = 2)");
    assert!(moved.iter().all(|(parent, _)| parent == "world"));
}
