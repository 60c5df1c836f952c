//! Env step throughput: one policy step (turn and drive with collision checks, sonar cones
//! cast through rapier's query pipeline, failure test), with the rule-based recovery after a
//! failure counted in, on the default world `worlds/corridor.toml`, in steady state after a
//! warm-up. Actions are uniformly random from a seeded RNG, so failures happen at the rate a
//! fresh learner sees them.
//!
//! Run: `cargo bench --bench env_step`. Targets (one core): `disc_single_ray` ≤ 1.9 µs,
//! `p2dx_default` ≤ 6 µs. The time measured is the benchmark thread's CPU time (see `common`),
//! so that other load on a shared machine does not inflate it.

mod common;

use std::hint::black_box;
use std::path::PathBuf;
use std::sync::Arc;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use sonarq_sim::{ChaCha8Rng, Env, EnvConfig, RobotConfig, SonarConfig, World};

const WARM_UP_STEPS: usize = 20_000;

/// `worlds/corridor.toml`, found from the root package or from the `sonarq-sim` crate.
fn corridor() -> Arc<World> {
    let manifest = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let path = [manifest.join("worlds/corridor.toml"), manifest.join("../../worlds/corridor.toml")]
        .into_iter()
        .find(|p| p.exists())
        .expect("worlds/corridor.toml next to the workspace root");
    Arc::new(World::load(path).expect("the default world loads"))
}

/// One random action; a failure is followed by the recovery. Returns the reward.
fn step(env: &mut Env, rng: &mut ChaCha8Rng) -> f64 {
    let action = rng.random_range(0..env.num_actions());
    let outcome = env.step(action).expect("valid action on a recovered env");
    if outcome.failure {
        env.recover().expect("recovery succeeds");
    }
    outcome.reward
}

fn env_step(c: &mut Criterion) {
    let world = corridor();
    let configs = [
        (
            "disc_single_ray",
            EnvConfig {
                robot: RobotConfig::disc(),
                sonar: SonarConfig::single_ray(),
                ..EnvConfig::default()
            },
        ),
        ("p2dx_default", EnvConfig::default()),
    ];
    let mut group = c.benchmark_group("env_step");
    group.throughput(Throughput::Elements(1));
    for (id, config) in configs {
        let mut env = Env::new(Arc::clone(&world), config, 3).expect("valid config");
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        for _ in 0..WARM_UP_STEPS {
            step(&mut env, &mut rng);
        }
        group.bench_function(id, |b| {
            b.iter_custom(|iters| {
                common::time_on_cpu(iters, || {
                    black_box(step(&mut env, &mut rng));
                })
            });
        });
    }
    group.finish();
}

criterion_group!(benches, env_step);
criterion_main!(benches);
