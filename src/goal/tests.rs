//! The `task` key and `[goal]` table as the goal hook needs them: the learner's inputs follow
//! the task, and bad keys are named.

use super::Coordination;
use crate::config::{ConfigLayers, RunConfig};

fn goal_config(coordination: Coordination, steps: u64) -> RunConfig {
    let mut layers = ConfigLayers::new();
    let text = format!("steps = {steps}\ntask = \"goal\"\n[goal]\ncoordination = \"{coordination:?}\"\n")
        .to_lowercase();
    layers.add_toml(&text, "goal.toml").expect("valid TOML");
    layers.build().expect("a goal config")
}

#[test]
fn the_goal_task_sets_the_learners_inputs_and_validates_its_keys() {
    let coded = goal_config(Coordination::Coded, 10);
    assert_eq!(coded.agent.n_inputs, 8 + 5, "8 sonars and the default 4 + 1 goal inputs");
    assert_eq!(
        goal_config(Coordination::Arbitrated, 10).agent.n_inputs,
        8,
        "the avoider sees the sonars alone"
    );
    let mut bad = coded.clone();
    bad.goal.task.goal_radius_m = -1.0;
    let msg = bad.validate().unwrap_err().to_string();
    assert!(msg.contains("goal.task.goal_radius_m") && msg.contains("-1"), "{msg}");
    let mut bad = coded.clone();
    bad.goal.coding.bearing_units = 1;
    assert!(bad.validate().unwrap_err().to_string().contains("goal.coding.bearing_units"));
    let mut bad = coded;
    bad.agent.n_inputs = 8;
    let msg = bad.validate().unwrap_err().to_string();
    assert!(msg.contains("agent.n_inputs") && msg.contains("goal"), "{msg}");
    let err = RunConfig::from_toml_str("task = \"fetch\"\n", "c.toml").unwrap_err().to_string();
    assert!(err.contains("fetch"), "{err}");
}
