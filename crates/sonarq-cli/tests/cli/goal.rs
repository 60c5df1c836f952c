//! `train --task goal` in run.mcap: every new goal on `/goal`, every ended goal on `/events`.

use prost::Message;

use crate::common::{summary, train};

/// The messages of `topic` in the MCAP file `bytes`, decoded as `M`.
fn messages<M: Message + Default>(bytes: &[u8], topic: &str) -> Vec<M> {
    mcap::MessageStream::new(bytes)
        .expect("an MCAP file")
        .map(|m| m.expect("a readable message"))
        .filter(|m| m.channel.topic == topic)
        .map(|m| M::decode(&m.data[..]).expect("a protobuf message"))
        .collect()
}

#[test]
fn a_goal_run_logs_each_goal_on_slash_goal_and_each_reach_and_time_out_as_an_event() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let o = train(&[
        "--task",
        "goal",
        "--coordination",
        "arbitrated",
        "--world",
        "pillar_hall",
        "--steps",
        "3000",
        "--quiet",
        "--out",
        &out.display().to_string(),
    ]); // fmt: skip
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let goal = &summary(&out)["goal"];
    let (reached, timeouts) = (goal["goals_reached"].as_u64().unwrap(), goal["timeouts"].as_u64().unwrap());
    assert!(reached > 0, "the rule reaches goals in an open hall: {goal}");
    let bytes = std::fs::read(out.join("run.mcap")).unwrap();

    let logs: Vec<foxglove::messages::Log> = messages(&bytes, "/events");
    let count = |what: &str| logs.iter().filter(|l| l.message.contains(what)).count() as u64;
    assert_eq!((count("goal reached after"), count("goal timed out after")), (reached, timeouts));

    let goals: Vec<foxglove::messages::SceneUpdate> = messages(&bytes, "/goal");
    // The first goal, then one per goal that ended (the next is given at once; a drawn goal can
    // repeat a position only by chance).
    assert_eq!(goals.len() as u64, 1 + goal["goals_attempted"].as_u64().unwrap(), "{goal}");
    let disc = goals[0].entities[0].cylinders[0];
    assert_eq!(disc.size.map(|s| s.x), Some(0.6), "the 0.3 m reach radius, as a diameter");

    let plain = dir.path().join("plain");
    let o = train(&["--steps", "500", "--quiet", "--out", &plain.display().to_string()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary = mcap::Summary::read(&std::fs::read(plain.join("run.mcap")).unwrap()).unwrap().unwrap();
    assert!(summary.channels.values().all(|c| c.topic != "/goal"), "no /goal without the goal task");
}
