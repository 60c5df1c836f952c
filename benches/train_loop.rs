//! Train loop throughput: the facade's fused loop (`sonarq::run::run`: agent step, env step,
//! coarse coding, metrics, and after a failure the agent's failure update and the recovery)
//! with the default `RunConfig` (p2dx robot, 5-ray 15° sonar cones, N = 30) on
//! `worlds/corridor.toml`, recording off, in steady state after a 100 000-step warm-up.
//!
//! `corridor_map` is the same loop with `map.enabled` (issue 19: the mapper updated after every
//! step and recovery, its truth and metrics once per call): target ≤ 2× `corridor_default`.
//!
//! Run: `cargo bench --bench train_loop`. Target (issue 8): ≥ 150 000 steps/s on one core.
//! As in `env_step`, the time measured is the benchmark thread's CPU time (see `common`; the
//! loop is single-threaded), so other load on a shared machine does not inflate it.

mod common;

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use sonarq::RunConfig;
use sonarq::learn::Agent;
use sonarq::run::{Mode, run};
use sonarq::sim::World;

const WARM_UP_STEPS: u64 = 100_000;
/// Steps per timed call of `run`: its set-up (Env, metrics grids) is amortised over them.
const STEPS_PER_CALL: u64 = 10_000;

fn corridor() -> Arc<World> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("worlds/corridor.toml");
    Arc::new(World::load(path).expect("the default world loads"))
}

/// `steps` policy steps of the training loop from `agent`; returns the agent afterwards.
fn train(world: &Arc<World>, config: &mut RunConfig, agent: Agent, steps: u64) -> Agent {
    config.steps = steps;
    // A new seed per call, so that successive calls do not replay one simulator stream.
    config.seed += 1;
    let stop = AtomicBool::new(false);
    let valid = config.clone().validate().expect("the default config is valid");
    run(std::slice::from_ref(world), &valid, agent, Mode::Train, None, &stop, &mut |_| {})
        .expect("the default run is valid")
        .agent
}

fn train_loop(c: &mut Criterion) {
    let world = corridor();
    let mut config = RunConfig::default();
    config.record.every = 0;
    let fresh = Agent::new(config.agent.clone(), config.seed).expect("the default agent is valid");
    let mut agent = Some(train(&world, &mut config, fresh, WARM_UP_STEPS));
    let mut group = c.benchmark_group("train_loop");
    group.throughput(Throughput::Elements(STEPS_PER_CALL));
    group.sample_size(30);
    for (name, map) in [("corridor_default", false), ("corridor_map", true)] {
        config.map.enabled = map;
        group.bench_function(name, |b| {
            b.iter_custom(|iters| {
                common::time_on_cpu(iters, || {
                    let a = agent.take().expect("the agent is put back after every call");
                    agent = Some(train(&world, &mut config, a, STEPS_PER_CALL));
                })
            });
        });
    }
    group.finish();
}

criterion_group!(benches, train_loop);
criterion_main!(benches);
