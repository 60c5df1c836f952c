//! Train loop throughput: the facade's fused loop (`sonarq::run::run`: agent step, env step,
//! coarse coding, metrics, and after a failure the agent's failure update and the recovery)
//! with the default `RunConfig` (p2dx robot, 5-ray 15° sonar cones, N = 30) on
//! `worlds/corridor.toml`, recording off, in steady state after a 100 000-step warm-up.
//!
//! `corridor_map` is the same loop with `map.enabled` (issue 19: the mapper updated after every
//! step and recovery, its truth and metrics once per call): target ≤ 2× `corridor_default`.
//!
//! The `train_loop_world` group runs the same loop, in one run, on the corridor and on every
//! public map of the shared maps folder (`$SONARQ_SHARED_MAPS`, else `../shared/maps` beside the
//! repository; skipped with a note when absent), and `world_load` times loading willow and
//! columbia (issue 17: willow ≥ 0.33× and columbia ≥ 0.2× the corridor's steps/s, willow loads
//! in under 100 ms).
//!
//! The `train_loop_movers` group runs the loop on the corridor and on the same corridor with ten
//! movers (issue 20: `worlds/corridor_movers.toml`'s four and six more discs bouncing along the
//! corridor's legs): target ≥ 0.5× the static corridor's steps/s.
//!
//! Run: `cargo bench --bench train_loop`. Target (issue 8): ≥ 150 000 steps/s on one core.
//! As in `env_step`, the time measured is the benchmark thread's CPU time (see `common`; the
//! loop is single-threaded), so other load on a shared machine does not inflate it.

mod common;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use criterion::measurement::WallTime;
use criterion::{BenchmarkGroup, Criterion, Throughput, criterion_group, criterion_main};
use sonarq::RunConfig;
use sonarq::learn::Agent;
use sonarq::run::{Mode, run};
use sonarq::sim::{Mover, MoverMode, MoverShape, World};

const WARM_UP_STEPS: u64 = 100_000;
/// Steps per timed call of `run`: its set-up (Env, metrics grids) is amortised over them.
const STEPS_PER_CALL: u64 = 10_000;
/// Warm-up and steps per timed call of the per-world group (the large maps are slower).
const WORLD_WARM_UP_STEPS: u64 = 20_000;
const WORLD_STEPS_PER_CALL: u64 = 2_000;
/// The public maps of the per-world group, relative to the shared maps folder (`testmap` and
/// `testmap2` are left out: no free pose fits the robot in them).
const PUBLIC_MAPS: [&str; 6] = [
    "ros/willow/willow.yaml",
    "aria/columbia.map",
    "aria/office.map",
    "aria/ActivMediaLab.map",
    "aria/triangle.map",
    "ros/TenByTen.yaml",
];

fn corridor() -> Arc<World> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("worlds/corridor.toml");
    Arc::new(World::load(path).expect("the default world loads"))
}

/// The corridor with ten movers: `worlds/corridor_movers.toml`'s four, and six discs of 0.15 m
/// bouncing at 0.3 m/s along the middle of six more of its legs.
fn corridor_ten_movers() -> Arc<World> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("worlds/corridor_movers.toml");
    let world = World::load(path).expect("the corridor with movers loads");
    let mut movers = world.movers().to_vec();
    let legs = [
        ([2.0, 3.0], [2.0, 5.5]),
        ([3.0, 6.0], [6.5, 6.0]),
        ([7.0, 6.5], [7.0, 9.5]),
        ([14.0, 8.0], [17.5, 8.0]),
        ([13.0, 8.5], [13.0, 11.5]),
        ([14.0, 12.0], [17.5, 12.0]),
    ];
    movers.extend(legs.into_iter().map(|(a, b)| Mover {
        shape: MoverShape::Circle { radius: 0.15 },
        waypoints: vec![a, b],
        speed_mps: 0.3,
        mode: MoverMode::Bounce,
    }));
    Arc::new(world.with_movers(movers).expect("the six extra paths keep clear of the walls"))
}

/// The shared maps folder, if there is one.
fn shared_maps() -> Option<PathBuf> {
    let dir = std::env::var_os("SONARQ_SHARED_MAPS")
        .map_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/maps"), PathBuf::from);
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!("note: {} does not exist; the public maps are skipped", dir.display());
        None
    }
}

/// The short name of a map file (`willow`, `columbia`, ...).
fn stem(path: &Path) -> String {
    path.file_stem().map_or_else(|| path.display().to_string(), |s| s.to_string_lossy().into_owned())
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

/// Benchmarks `name`: the default run on `world` (mapping too if `map`) after `warm_up` steps,
/// `steps` per timed call.
fn bench_training(
    group: &mut BenchmarkGroup<'_, WallTime>,
    name: &str,
    world: &Arc<World>,
    (warm_up, steps): (u64, u64),
    map: bool,
) {
    let mut config = RunConfig::default();
    config.record.every = 0;
    config.map.enabled = map;
    let fresh = Agent::new(config.agent.clone(), config.seed).expect("the default agent is valid");
    let mut agent = Some(train(world, &mut config, fresh, warm_up));
    group.bench_function(name, |b| {
        b.iter_custom(|iters| {
            common::time_on_cpu(iters, || {
                let a = agent.take().expect("the agent is put back after every call");
                agent = Some(train(world, &mut config, a, steps));
            })
        });
    });
}

fn train_loop(c: &mut Criterion) {
    let mut group = c.benchmark_group("train_loop");
    group.throughput(Throughput::Elements(STEPS_PER_CALL));
    group.sample_size(30);
    let world = corridor();
    for (name, map) in [("corridor_default", false), ("corridor_map", true)] {
        bench_training(&mut group, name, &world, (WARM_UP_STEPS, STEPS_PER_CALL), map);
    }
    group.finish();
}

/// The train loop on the static corridor and on the corridor with ten movers, in one run.
fn train_loop_movers(c: &mut Criterion) {
    let mut group = c.benchmark_group("train_loop_movers");
    group.throughput(Throughput::Elements(STEPS_PER_CALL));
    group.sample_size(20);
    for (name, world) in [("corridor_static", corridor()), ("corridor_10_movers", corridor_ten_movers())] {
        bench_training(&mut group, name, &world, (WORLD_WARM_UP_STEPS, STEPS_PER_CALL), false);
    }
    group.finish();
}

/// The train loop on the corridor and every public map, one after the other in one run.
fn train_loop_world(c: &mut Criterion) {
    let mut worlds = vec![("corridor".to_owned(), corridor())];
    if let Some(dir) = shared_maps() {
        for map in PUBLIC_MAPS {
            let path = dir.join(map);
            worlds.push((stem(&path), Arc::new(World::load(&path).expect("the public map loads"))));
        }
    }
    let mut group = c.benchmark_group("train_loop_world");
    group.throughput(Throughput::Elements(WORLD_STEPS_PER_CALL));
    group.sample_size(10);
    for (name, world) in worlds {
        bench_training(&mut group, &name, &world, (WORLD_WARM_UP_STEPS, WORLD_STEPS_PER_CALL), false);
    }
    group.finish();
}

/// Loading willow and columbia from their files (parse, merge, build, index, free grid).
fn world_load(c: &mut Criterion) {
    let Some(dir) = shared_maps() else {
        return;
    };
    let mut group = c.benchmark_group("world_load");
    group.sample_size(10);
    for map in &PUBLIC_MAPS[..2] {
        let path = dir.join(map);
        group.bench_function(stem(&path), |b| {
            b.iter_custom(|iters| {
                common::time_on_cpu(iters, || {
                    std::hint::black_box(World::load(&path).expect("the public map loads"));
                })
            });
        });
    }
    group.finish();
}

criterion_group!(benches, train_loop, train_loop_world, train_loop_movers, world_load);
criterion_main!(benches);
