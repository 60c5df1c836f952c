//! The paper's claim, measured: after training on a shipped corridor, the greedy agent fails at
//! most half as often per 100 m as an untrained one, on every one of 3 seeds.
//!
//! Coverage is printed, not asserted: with a −1-only reward some seeds learn to circle on the
//! spot (always "turn left and go"), which never fails and covers almost nothing.

use std::sync::atomic::AtomicBool;

use sonarq::{Job, Mode, RunConfig};

fn job(mode: Mode, seed: u64, steps: u64, agent: Option<sonarq::learn::Agent>) -> sonarq::JobResult {
    let mut config = RunConfig { seed, steps, ..RunConfig::default() };
    config.record.every = 0;
    let config = config.validate().expect("a valid config");
    let world = sonarq::LoadedWorld::resolve("corridor").expect("the shipped corridor");
    let job = Job { worlds: vec![world], config, mode, agent, out: None };
    job.execute(&AtomicBool::new(false), &mut |_| {}).expect("the run succeeds")
}

#[test]
fn training_at_least_halves_the_failure_rate_on_three_seeds() {
    for seed in [1, 2, 3] {
        let trained = job(Mode::Train, seed, 100_000, None).outcome.agent;
        let before = job(Mode::Eval, seed, 10_000, None).summary;
        let after = job(Mode::Eval, seed, 10_000, Some(trained)).summary;
        let (b, a) = (before.total.failures_per_100m, after.total.failures_per_100m);
        eprintln!(
            "seed {seed}: untrained {b:.2} failures/100 m (coverage {:.2}), trained {a:.2} (coverage {:.2})",
            before.total.coverage, after.total.coverage
        );
        assert!(a <= 0.5 * b, "seed {seed}: trained {a:.2} vs untrained {b:.2} failures per 100 m");
    }
}

#[test]
fn eval_does_not_change_the_agent() {
    let trained = job(Mode::Train, 4, 3_000, None).outcome.agent;
    let evaluated = job(Mode::Eval, 4, 3_000, Some(trained.clone())).outcome.agent;
    assert_eq!(evaluated.weights(), trained.weights());
    assert_eq!(evaluated.q(), trained.q());
}
