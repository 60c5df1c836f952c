//! Goal seeking (issue 18) through the whole loop: the learner's inputs follow the task and bad
//! `[goal]` keys are named; both coordinations run, report `goal` and
//! repeat bit for bit; the wander task reports none; `eval --agent` takes the task from the
//! agent's training run.

use std::sync::atomic::AtomicBool;

use sonarq::config::{ConfigLayers, Coordination, RunConfig, TaskKind};
use sonarq::{Job, LoadedWorld, Mode};

fn goal_config(coordination: Coordination, steps: u64) -> RunConfig {
    let mut layers = ConfigLayers::new();
    let text = format!("steps = {steps}\ntask = \"goal\"\n[goal]\ncoordination = \"{coordination:?}\"\n")
        .to_lowercase();
    layers.add_toml(&text, "goal.toml").expect("valid TOML");
    layers.build().expect("a goal config")
}

fn run(config: RunConfig, mode: Mode) -> sonarq::JobResult {
    let world = LoadedWorld::resolve("pillar_hall").expect("the shipped hall");
    let job =
        Job { worlds: vec![world], config: config.validate().expect("valid"), mode, agent: None, out: None };
    job.execute(&AtomicBool::new(false), &mut |_| {}).expect("the run succeeds")
}

#[test]
fn both_coordinations_reach_goals_report_them_and_repeat_bit_for_bit() {
    for coordination in [Coordination::Coded, Coordination::Arbitrated] {
        let a = run(goal_config(coordination, 3000), Mode::Train);
        let g = a.summary.goal.expect("a goal run reports `goal`");
        assert_eq!(a.summary.task, "goal");
        assert!(g.goals_attempted > 0, "{coordination:?}: 3000 steps finish some goal: {g:?}");
        assert_eq!(g.goals_attempted, g.goals_reached + g.timeouts + g.abandoned, "{g:?}");
        assert!((0.0..=1.0).contains(&g.spl) && g.spl <= g.success_rate + 1e-12, "{g:?}");
        let b = run(goal_config(coordination, 3000), Mode::Train);
        assert_eq!(
            serde_json::to_string(&g).ok(),
            serde_json::to_string(&b.summary.goal).ok(),
            "one seed, one run"
        );
        assert_eq!(a.outcome.trajectory, b.outcome.trajectory);
    }
    let rule = run(goal_config(Coordination::Arbitrated, 3000), Mode::Train).summary.goal.expect("goal");
    assert!(rule.goals_reached > 0, "turning toward the goal in an open hall reaches some: {rule:?}");
}

#[test]
fn the_wander_task_reports_no_goal() {
    let r = run(RunConfig { steps: 50, ..RunConfig::default() }, Mode::Train);
    assert_eq!((r.summary.task, r.summary.goal), ("wander", None));
    assert_eq!(RunConfig::default().task, TaskKind::Wander);
}

#[test]
fn eval_takes_the_task_from_the_training_runs_config_where_no_layer_set_it() {
    let dir = tempfile::tempdir().expect("a temp dir");
    let trained = goal_config(Coordination::Arbitrated, 10);
    std::fs::write(dir.path().join("config.toml"), trained.to_toml_string().expect("TOML")).expect("written");
    let mut layers = ConfigLayers::new();
    layers.set("goal.task.steps_per_goal", serde_json::json!(77), "--set").expect("a key");
    assert!(sonarq::trained::adopt_training_run(&mut layers, &dir.path().join("agent.json")).expect("read"));
    let c = layers.build().expect("a config");
    assert_eq!((c.task, c.goal.coordination), (TaskKind::Goal, Coordination::Arbitrated));
    assert_eq!(c.goal.task.steps_per_goal, 77, "a key a layer set wins over the training run's");
    let mut none = ConfigLayers::new();
    assert!(
        !sonarq::trained::adopt_training_run(&mut none, &dir.path().join("elsewhere").join("agent.json"))
            .expect("ok")
    );
    assert_eq!(none.build().expect("a config").task, TaskKind::Wander);
}

#[test]
fn eval_takes_a_presets_coding_actions_and_escape_from_the_training_run() {
    let dir = tempfile::tempdir().expect("a temp dir");
    let mut preset = ConfigLayers::new();
    preset.add_preset("goal").expect("a preset");
    let mut trained = preset.build().expect("a config");
    trained.worlds.restart_every = 5000;
    std::fs::write(dir.path().join("config.toml"), trained.to_toml_string().expect("TOML")).expect("written");
    let mut layers = ConfigLayers::new();
    assert!(sonarq::trained::adopt_training_run(&mut layers, &dir.path().join("agent.json")).expect("read"));
    let c = layers.build().expect("a config");
    assert_eq!(c.env.actions, trained.env.actions, "the agent's actions");
    assert_eq!(c.coding, trained.coding, "the agent's input coding");
    assert_eq!(c.env.escape, trained.env.escape, "the escape it was trained with");
    assert_eq!(c.goal.task.guidance, sonarq::sim::goal::Guidance::Planned);
    assert_eq!(c.worlds.restart_every, 0, "how the eval runs is not the training's business");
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

#[test]
fn a_checkpoint_moved_away_from_its_run_still_says_what_it_was_trained_with() {
    let dir = tempfile::tempdir().expect("a temp dir");
    let mut layers = ConfigLayers::new();
    layers.add_preset("goal").expect("a preset");
    layers.set("steps", serde_json::json!(300), "test").expect("a key");
    let trained = layers.build().expect("a config");
    let world = LoadedWorld::resolve("pillar_hall").expect("the shipped hall");
    let out = sonarq::run_dir::RunDir::prepare(&dir.path().join("run"), false).expect("a run folder");
    let job: Job = Job {
        worlds: vec![world],
        config: trained.clone().validate().expect("valid"),
        mode: Mode::Train,
        agent: None,
        out: Some(out),
    };
    job.execute(&AtomicBool::new(false), &mut |_| {}).expect("the run succeeds");
    let alone = dir.path().join("agent.json");
    std::fs::copy(dir.path().join("run").join("agent.json"), &alone).expect("copied");
    let mut eval = ConfigLayers::new();
    assert!(sonarq::trained::adopt_training_run(&mut eval, &alone).expect("read"), "the checkpoint knows");
    let c = eval.build().expect("a config");
    assert_eq!((c.task, c.goal), (TaskKind::Goal, trained.goal), "task and [goal]");
    assert_eq!(
        (c.coding, &c.env.actions, c.env.escape),
        (trained.coding, &trained.env.actions, trained.env.escape)
    );
    let loaded = sonarq_learn_agent(&alone);
    assert_eq!(loaded, 4, "the checkpoint is still an ordinary agent of the preset's 4 actions");
}

/// The action count of the agent checkpoint at `path`.
fn sonarq_learn_agent(path: &std::path::Path) -> usize {
    use sonarq::learn::Learner as _;
    sonarq::learn::AnyLearner::load(path).expect("a checkpoint").agent_config().n_actions
}
