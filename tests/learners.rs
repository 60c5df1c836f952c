//! The baseline learners (issue 9) through the whole run: seeded and bit-deterministic,
//! checkpoints that continue exactly, and a learning smoke test for the grid and linear learners
//! on the shipped corridor (`eval --agent` of each is in the CLI crate's tests).

use std::path::Path;
use std::sync::atomic::AtomicBool;

use sonarq::job::adopt_learner;
use sonarq::learn::{AnyLearner, GridQ, Learner, LearnerKind, LinearQ};
use sonarq::{AnyJob, Job, LoadedWorld, Mode, RunConfig};

fn corridor() -> LoadedWorld {
    LoadedWorld::resolve("corridor").expect("the shipped corridor")
}

fn config(learner: LearnerKind, seed: u64, steps: u64) -> RunConfig {
    let mut config = RunConfig { seed, steps, learner, ..RunConfig::default() };
    config.record.every = 0;
    config
}

fn any_job(mode: Mode, config: RunConfig, agent: Option<AnyLearner>) -> sonarq::JobResult<AnyLearner> {
    let mut config = config;
    if let Some(agent) = &agent {
        adopt_learner(&mut config, agent);
    }
    let config = config.validate().expect("a valid config");
    let job = AnyJob { worlds: vec![corridor()], config, mode, agent, out: None };
    job.execute(&AtomicBool::new(false), &mut |_| {}).expect("the run succeeds")
}

#[test]
fn every_learner_is_bit_deterministic_and_seeded() {
    for kind in LearnerKind::ALL {
        let a = any_job(Mode::Train, config(kind, 5, 4000), None);
        let b = any_job(Mode::Train, config(kind, 5, 4000), None);
        let c = any_job(Mode::Train, config(kind, 6, 4000), None);
        assert_eq!(a.outcome.agent.checkpoint_json(), b.outcome.agent.checkpoint_json(), "{kind:?}");
        assert_eq!(a.summary.total.distance_m.to_bits(), b.summary.total.distance_m.to_bits());
        assert_ne!(a.outcome.agent.checkpoint_json(), c.outcome.agent.checkpoint_json(), "{kind:?}");
        assert_eq!(a.summary.learner, kind.name());
        assert_eq!(a.outcome.agent.kind(), kind);
    }
}

#[test]
fn the_kohonen_any_job_is_the_typed_job_bit_for_bit() {
    let typed = Job {
        worlds: vec![corridor()],
        config: config(LearnerKind::Kohonen, 2, 3000).validate().unwrap(),
        mode: Mode::Train,
        agent: None,
        out: None,
    }
    .execute(&AtomicBool::new(false), &mut |_| {})
    .unwrap();
    let any = any_job(Mode::Train, config(LearnerKind::Kohonen, 2, 3000), None);
    assert_eq!(AnyLearner::Kohonen(typed.outcome.agent), any.outcome.agent);
    assert_eq!(typed.summary.total, any.summary.total);
    assert_eq!(any.summary.clusters, Some(30));
}

#[test]
fn a_typed_job_refuses_a_config_for_another_learner() {
    let job: Job<GridQ> = Job {
        worlds: vec![corridor()],
        config: config(LearnerKind::Linear, 0, 10).validate().unwrap(),
        mode: Mode::Train,
        agent: None,
        out: None,
    };
    let err = job.execute(&AtomicBool::new(false), &mut |_| {}).unwrap_err().to_string();
    assert!(err.contains("learner") && err.contains("linear"), "{err}");
}

#[test]
fn saving_mid_run_and_continuing_is_the_uninterrupted_run() {
    for kind in [LearnerKind::Grid, LearnerKind::Linear, LearnerKind::Grow] {
        let first = any_job(Mode::Train, config(kind, 3, 2000), None).outcome.agent;
        let text = first.checkpoint_json();
        let loaded = AnyLearner::from_checkpoint_json(&text, Path::new("mid.json")).unwrap();
        assert_eq!(loaded, first, "{kind:?}: the checkpoint holds the whole state");
        // Continue both the loaded and the in-memory learner on the same simulated run.
        let cont_a = any_job(Mode::Train, config(kind, 3, 2000), Some(loaded)).outcome.agent;
        let cont_b = any_job(Mode::Train, config(kind, 3, 2000), Some(first)).outcome.agent;
        assert_eq!(cont_a, cont_b, "{kind:?}: a loaded learner continues exactly");
    }
}

#[test]
fn grid_linear_and_growing_learners_fail_less_than_untrained_after_50k_steps() {
    for kind in [LearnerKind::Grid, LearnerKind::Linear, LearnerKind::Grow] {
        let trained = any_job(Mode::Train, config(kind, 1, 50_000), None).outcome.agent;
        let before = any_job(Mode::Eval, config(kind, 1, 5000), None).summary.total.failures_per_100m;
        let after = any_job(Mode::Eval, config(kind, 1, 5000), Some(trained)).summary.total.failures_per_100m;
        eprintln!("{kind:?}: untrained {before:.2} failures/100 m, trained {after:.2}");
        assert!(after < 0.5 * before, "{kind:?}: trained {after:.2} vs untrained {before:.2} failures/100 m");
    }
}

#[test]
fn typed_learners_load_their_own_checkpoints_only() {
    let grid = any_job(Mode::Train, config(LearnerKind::Grid, 0, 500), None).outcome.agent;
    let text = grid.checkpoint_json();
    assert!(GridQ::from_checkpoint_json(&text, Path::new("g")).is_ok());
    assert!(LinearQ::from_checkpoint_json(&text, Path::new("g")).is_err());
    assert!(sonarq::learn::Agent::from_checkpoint_json(&text, Path::new("g")).is_err());
}
