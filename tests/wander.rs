//! The training terms beyond the paper that `--preset wander` bundles, through the whole run:
//! each one changes the run it is added to, restarts jump at their period, and the preset stays
//! bit-deterministic per seed (the suite that measures it is `experiments/wander_suite.py`).

use std::sync::atomic::AtomicBool;

use sonarq::config::ConfigLayers;
use sonarq::learn::Learner;
use sonarq::{Job, LoadedWorld, Mode, RunConfig};

fn wander(steps: u64, seed: u64) -> RunConfig {
    let mut layers = ConfigLayers::new();
    layers.add_preset("wander").expect("the preset loads");
    let mut config = layers.build().expect("the preset builds");
    config.steps = steps;
    config.seed = seed;
    config.record.every = 0;
    config.trajectory_steps = 0;
    config
}

fn run(config: RunConfig, mode: Mode) -> sonarq::JobResult {
    let world = LoadedWorld::resolve("office").expect("the shipped office");
    let job =
        Job { worlds: vec![world], config: config.validate().expect("valid"), mode, agent: None, out: None };
    job.execute(&AtomicBool::new(false), &mut |_| {}).expect("the run succeeds")
}

fn train(config: RunConfig) -> sonarq::JobResult {
    run(config, Mode::Train)
}

/// Indices where the robot moved more than 0.5 m in one step (a restart or an external reset).
fn jumps(r: &sonarq::JobResult) -> Vec<usize> {
    let path = &r.outcome.trajectory;
    (1..path.len())
        .filter(|&i| (path[i][0] - path[i - 1][0]).hypot(path[i][1] - path[i - 1][1]) > 0.5)
        .collect()
}

fn fingerprint(r: &sonarq::JobResult) -> (String, u64, u64) {
    (r.outcome.agent.checkpoint_json(), r.summary.total.failures, r.summary.total.distance_m.to_bits())
}

#[test]
fn the_preset_is_bit_deterministic_per_seed() {
    let (a, b, c) = (train(wander(3000, 4)), train(wander(3000, 4)), train(wander(3000, 5)));
    assert_eq!(fingerprint(&a), fingerprint(&b));
    assert_ne!(fingerprint(&a), fingerprint(&c));
    assert_eq!(a.outcome.agent.config().n_actions, 4);
}

/// A key and how to turn its term off.
type Removal = (&'static str, fn(&mut RunConfig));

#[test]
fn each_term_changes_the_run_it_is_taken_from() {
    let base = fingerprint(&train(wander(3000, 1)));
    let without: [Removal; 5] = [
        ("reward.actions", |c| c.reward.actions.clear()),
        ("reward.proximity_cost", |c| c.reward.proximity_cost = 0.0),
        ("coding.min_of_last", |c| c.coding.min_of_last = 1),
        ("coding.scale", |c| c.coding.scale = sonarq::learn::CodingScale::Linear),
        ("agent.epsilon_decay_steps", |c| c.agent.epsilon_decay_steps = 0),
    ];
    for (key, drop) in without {
        let mut config = wander(3000, 1);
        drop(&mut config);
        assert_ne!(fingerprint(&train(config)), base, "{key} had no effect");
    }
}

#[test]
fn restarts_jump_at_their_period_and_only_while_training() {
    let mut config = wander(2000, 2);
    config.worlds.restart_every = 400;
    let r = train(config.clone());
    let external = |r: &sonarq::JobResult| usize::try_from(r.summary.total.external_resets).expect("small");
    // Four restarts (after steps 400, 800, 1200, 1600; the one after 2000 ends the run), each a
    // jump unless the random pose happened to land within 0.5 m, plus any external reset.
    let trained = jumps(&r);
    assert!((3..=4 + external(&r)).contains(&trained.len()), "{trained:?}");
    assert!(trained.iter().filter(|&&i| i % 400 == 0).count() >= 3, "{trained:?}");
    let evaluated = run(config, Mode::Eval);
    assert_eq!(jumps(&evaluated).len(), external(&evaluated), "no restarts in eval");
}
