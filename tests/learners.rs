//! The baseline learners (issue 9) through the whole run: seeded and bit-deterministic,
//! checkpoints that continue exactly and evaluate through `eval --agent`, and a learning smoke
//! test for the grid and linear learners on the shipped corridor.

mod common;

use std::path::Path;
use std::sync::atomic::AtomicBool;

use sonarq::learn::{AnyLearner, GridQ, Learner, LearnerKind, LinearQ};
use sonarq::{AnyJob, Job, Mode, RunConfig};

fn config(learner: LearnerKind, seed: u64, steps: u64) -> RunConfig {
    let mut config = RunConfig { seed, steps, learner, ..RunConfig::default() };
    config.record.every = 0;
    config
}

fn any_job(mode: Mode, config: RunConfig, agent: Option<AnyLearner>) -> sonarq::JobResult<AnyLearner> {
    let job = AnyJob { world: "corridor".into(), config, mode, agent, out: None };
    job.execute(&AtomicBool::new(false), &mut |_| {}).expect("the run succeeds")
}

#[test]
fn every_learner_is_bit_deterministic_and_seeded() {
    for kind in LearnerKind::ALL {
        let a = any_job(Mode::Train, config(kind, 5, 4000), None);
        let b = any_job(Mode::Train, config(kind, 5, 4000), None);
        let c = any_job(Mode::Train, config(kind, 6, 4000), None);
        assert_eq!(a.outcome.agent.checkpoint_json(), b.outcome.agent.checkpoint_json(), "{kind:?}");
        assert_eq!(
            a.summary.total.figures.distance_m.to_bits(),
            b.summary.total.figures.distance_m.to_bits()
        );
        assert_ne!(a.outcome.agent.checkpoint_json(), c.outcome.agent.checkpoint_json(), "{kind:?}");
        assert_eq!(a.summary.learner, kind.name());
        assert_eq!(a.outcome.agent.kind(), kind);
    }
}

#[test]
fn the_kohonen_any_job_is_the_typed_job_bit_for_bit() {
    let typed = Job {
        world: "corridor".into(),
        config: config(LearnerKind::Kohonen, 2, 3000),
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
        world: "corridor".into(),
        config: config(LearnerKind::Linear, 0, 10),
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
fn train_learner_then_eval_agent_reads_the_kind_from_the_checkpoint() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["grid", "linear", "grow"] {
        let out = dir.path().join(name);
        let o = common::train(&[
            "--learner",
            name,
            "--steps",
            "2000",
            "--record",
            "off",
            "--quiet",
            "--out",
            &out.display().to_string(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let s = common::summary(&out);
        assert_eq!(s["learner"], name);
        assert!(s["clusters"].is_null());
        let (header, rows) = common::metrics(&out);
        assert_eq!(common::column(&header, &rows, "steps").iter().sum::<f64>(), 2000.0);
        let config = std::fs::read_to_string(out.join("config.toml")).unwrap();
        assert!(config.contains(&format!("learner = \"{name}\"")), "{config}");
        let eval_out = dir.path().join(format!("{name}-eval"));
        let o = common::eval(&[
            "--agent",
            &out.join("agent.json").display().to_string(),
            "--steps",
            "500",
            "--quiet",
            "--out",
            &eval_out.display().to_string(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert_eq!(common::summary(&eval_out)["learner"], name);
    }
    let o = common::train(&["--learner", "dqn", "--steps", "5"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("dqn"), "{err}");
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
