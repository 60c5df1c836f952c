//! `VecEnv::step` throughput: n = 1, 64 and 1024 environments (default p2dx robot, 5-ray sonar
//! cones) on `worlds/corridor.toml`, stepped in parallel by rayon with uniformly random actions;
//! an environment that failed recovers inside its next step, and that is counted in. Steady
//! state after a warm-up; throughput is n env-steps per `step` call.
//!
//! Run: `cargo bench --bench vec_env`. Target (issue 6): n = 64 ≥ 640 000 env-steps/s on 2 cores.
//! The work runs on rayon's pool, so this is wall-clock time: run it on an otherwise idle
//! machine.

use std::hint::black_box;
use std::path::PathBuf;
use std::sync::Arc;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use sonarq_sim::{ChaCha8Rng, EnvConfig, VecEnv, World};

/// Environment-steps of warm-up per environment count (at least 20 steps each).
const WARM_UP_ENV_STEPS: usize = 200_000;
/// Distinct action rows cycled through (pre-drawn, so the RNG is not timed).
const ACTION_ROWS: usize = 64;

fn corridor() -> Arc<World> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("worlds/corridor.toml");
    Arc::new(World::load(path).expect("the default world loads"))
}

fn vec_env(c: &mut Criterion) {
    let world = corridor();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut group = c.benchmark_group("vec_env");
    for n in [1, 64, 1024] {
        let mut envs = VecEnv::new(&world, &EnvConfig::default(), n, 9).expect("valid config");
        let actions: Vec<Vec<usize>> = (0..ACTION_ROWS)
            .map(|_| (0..n).map(|_| rng.random_range(0..envs.num_actions())).collect())
            .collect();
        for t in 0..(WARM_UP_ENV_STEPS / n).max(20) {
            envs.step(&actions[t % ACTION_ROWS]).expect("valid actions");
        }
        let mut t = 0;
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| {
                t += 1;
                black_box(envs.step(&actions[t % ACTION_ROWS]).expect("valid actions").len())
            });
        });
    }
    group.finish();
}

criterion_group!(benches, vec_env);
criterion_main!(benches);
