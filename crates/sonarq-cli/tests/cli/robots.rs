//! `train --robots K` (issue 20): several robots in one world, each with its own learner;
//! summary.json's `robots` list, one checkpoint per robot, run.mcap's frame per robot,
//! determinism, and the clear errors of what a run of several robots does not do.

use std::path::Path;

use crate::common::{column, eval, metrics, summary, train};

fn run(out: &Path, extra: &[&str]) -> serde_json::Value {
    let out_arg = out.display().to_string();
    let args = [
        &["--robots", "3", "--steps", "1500", "--window", "500", "--seed", "4", "--quiet", "--out", &out_arg],
        extra,
    ]
    .concat();
    let o = train(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    summary(out)
}

fn error_of(o: &std::process::Output) -> String {
    assert!(!o.status.success(), "refused");
    let err = String::from_utf8_lossy(&o.stderr).trim().to_owned();
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    err
}

#[test]
fn three_robots_write_one_summary_entry_and_one_checkpoint_each_and_their_figures_add_up() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("run");
    let s = run(&out, &[]);
    let robots = s["robots"].as_array().expect("summary.json has a robots list");
    assert_eq!(robots.len(), 3, "one entry per robot");
    assert_eq!(s["steps"], 3 * 1500, "the top level counts every robot's steps");
    for key in ["steps", "failures", "collisions", "mover_collisions", "external_resets"] {
        let sum: u64 = robots.iter().map(|r| r[key].as_u64().expect(key)).sum();
        assert_eq!(sum, s[key].as_u64().expect(key), "{key}: the robots add up to the run");
    }
    let driven: f64 = robots.iter().map(|r| r["distance_m"].as_f64().expect("distance")).sum();
    assert!((driven - s["distance_m"].as_f64().expect("distance")).abs() < 1e-6);
    for (i, r) in robots.iter().enumerate() {
        assert_eq!(r["robot"], i);
        assert_eq!(r["steps"], 1500);
        let (hits, collisions) = (
            r["robot_collisions"].as_u64().expect("robot_collisions"),
            r["collisions"].as_u64().expect("collisions"),
        );
        assert!(hits <= collisions, "robot collisions are collisions: {r}");
        assert!(r["visited_cells"].as_u64().expect("cells") > 0, "every robot drives somewhere: {r}");
    }
    let (header, rows) = metrics(&out);
    assert_eq!(column(&header, &rows, "steps").iter().sum::<f64>(), 4500.0, "the windows count every robot");
    for f in ["agent.json", "agent_robot_1.json", "agent_robot_2.json", "trajectory.png", "learning.png"] {
        assert!(out.join(f).is_file(), "{f} written");
    }
    assert_logs_robot_0_and_a_frame_for_each_other(&out, &robots[0]);
    let again = run(&dir.path().join("again"), &[]);
    assert_eq!(again["robots"], s["robots"], "one seed, one run");
    // Robot 1's checkpoint is evaluated by two robots.
    let agent = out.join("agent_robot_1.json").display().to_string();
    let evaluated = dir.path().join("eval").display().to_string();
    let o = eval(&["--agent", &agent, "--robots", "2", "--steps", "300", "--quiet", "--out", &evaluated]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(summary(Path::new(&evaluated))["robots"].as_array().map(Vec::len), Some(2));
}

/// `run.mcap` of the three-robot run in `out`: robot 0 as a one-robot run logs it (its
/// failures on `/events`), robots 1 and 2 as frames `robot_1`, `robot_2` on `/tf` every recorded
/// step (every 10th of 1500), drawn once on `/robots`.
fn assert_logs_robot_0_and_a_frame_for_each_other(out: &Path, robot_0: &serde_json::Value) {
    use foxglove::messages::{FrameTransform, Log, SceneUpdate};
    use prost::Message;
    let bytes = std::fs::read(out.join("run.mcap")).expect("run.mcap is written");
    let of = |topic: &str| -> Vec<Vec<u8>> {
        mcap::MessageStream::new(&bytes)
            .expect("an MCAP file")
            .map(|m| m.expect("a readable message"))
            .filter(|m| m.channel.topic == topic)
            .map(|m| m.data.to_vec())
            .collect()
    };
    let drawn = of("/robots");
    assert_eq!(drawn.len(), 1, "the other robots' outlines once");
    let update = SceneUpdate::decode(drawn[0].as_slice()).expect("a SceneUpdate");
    let frames: Vec<&str> = update.entities.iter().map(|e| e.frame_id.as_str()).collect();
    assert_eq!(frames, ["robot_1", "robot_2"]);
    let tf: Vec<FrameTransform> =
        of("/tf").iter().map(|d| FrameTransform::decode(d.as_slice()).expect("a transform")).collect();
    for frame in ["robot_1", "robot_2"] {
        let moves = tf.iter().filter(|t| t.child_frame_id == frame && t.parent_frame_id == "world").count();
        assert_eq!(moves, 150, "{frame}: every 10th of 1500 steps");
    }
    let failures = of("/events")
        .iter()
        .map(|d| Log::decode(d.as_slice()).expect("a log"))
        .filter(|l| l.message.contains("failure:"))
        .count();
    assert!(failures > 0, "robot 0 fails in 1500 early steps");
    assert_eq!(Some(failures as u64), robot_0["failures"].as_u64(), "robot 0's failures on /events");
}

#[test]
fn one_robot_keeps_the_summary_without_a_robots_list() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("run");
    let out_arg = out.display().to_string();
    let o = train(&["--robots", "1", "--steps", "300", "--quiet", "--out", &out_arg]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(summary(&out).get("robots").is_none(), "a one-robot run's summary.json is as before");
}

#[test]
fn what_several_robots_cannot_do_is_refused_naming_the_key() {
    let err = error_of(&train(&["--robots", "0", "--steps", "5", "--print-config"]));
    assert!(err.contains("`robots.count` = 0") && err.contains("[1, 64]"), "{err}");
    for (args, key) in [
        (&["--map"][..], "map.enabled"),
        (&["--task", "goal"][..], "task"),
        (&["--set", "worlds.restart_every=100"][..], "worlds.restart_every"),
    ] {
        let err = error_of(&train(&[&["--robots", "2", "--steps", "5"], args].concat()));
        assert!(err.contains(&format!("`{key}`")) && err.contains("several robots"), "{args:?}: {err}");
    }
    // Refused before a run folder is made (in the working directory, without --out).
    let dir = tempfile::tempdir().expect("tempdir");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_train"))
        .args(["--robots", "2", "--steps", "5", "--world", "corridor", "--world", "corridor"])
        .current_dir(dir.path())
        .output()
        .expect("train starts");
    let err = error_of(&o);
    assert!(err.contains("one world"), "{err}");
    assert_eq!(std::fs::read_dir(dir.path()).expect("readable").count(), 0, "no run folder left behind");
}
