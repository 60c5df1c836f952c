//! Mapper update cost: one `Mapper::update` with the Pioneer's eight 15° sonar cones (5 m
//! range) at 0.05 m cells on a 20 m × 20 m map, along a pre-drawn wander with pre-drawn
//! readings — 90 % echoes uniform in [0.5, 3] m, 10 % no echo — and the worst case, every cone
//! clear to 5 m.
//!
//! Run: `cargo bench -p sonarq-map --bench map_update`. Target (issue 19): at most twice the
//! training loop's step (`cargo bench --bench train_loop`, ≈ 1.25 µs), so that mapping every
//! step at most triples a run's time. As in the workspace's benches, the time measured is
//! the benchmark thread's CPU time, so other load on a shared machine does not inflate it.

#[path = "../../../benches/common/mod.rs"]
mod common;
#[path = "../tests/common/p2dx.rs"]
mod p2dx;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sonarq_map::{MapConfig, Mapper};

/// Pre-drawn updates cycled through (a power of two, more than fit in the branch predictor).
const SAMPLES: usize = 4096;

/// `SAMPLES` poses of a wander through the map — 0.1 m forward after a turn of 0 or ±30°, as
/// the training loop moves, turned back at the edges — and eight readings each, of which
/// `echo_prob` are echoes.
fn samples(echo_prob: f64) -> Vec<([f64; 3], [f64; 8])> {
    let mut rng = ChaCha8Rng::seed_from_u64(19);
    let mut pose = [10.0, 10.0, 0.0_f64];
    (0..SAMPLES)
        .map(|_| {
            pose[2] += [0.0, 30.0_f64.to_radians(), -30.0_f64.to_radians()][rng.random_range(0..3)];
            if !(2.0..18.0).contains(&pose[0]) || !(2.0..18.0).contains(&pose[1]) {
                pose[2] = (10.0 - pose[1]).atan2(10.0 - pose[0]);
            }
            pose[0] += 0.1 * pose[2].cos();
            pose[1] += 0.1 * pose[2].sin();
            let readings = std::array::from_fn(|_| {
                if rng.random_bool(echo_prob) { rng.random_range(0.5..3.0) } else { 5.0 }
            });
            (pose, readings)
        })
        .collect()
}

fn bench_case(c: &mut Criterion, name: &str, resolution_m: f64, echo_prob: f64) {
    let sonars = p2dx::p2dx_sonars();
    let config = MapConfig { resolution_m, ..MapConfig::default() };
    let mut map = Mapper::new(config, [0.0, 0.0, 20.0, 20.0]).expect("a valid map");
    let samples = samples(echo_prob);
    let mut next = 0;
    let mut group = c.benchmark_group("map_update");
    group.throughput(Throughput::Elements(1));
    group.bench_function(name, |b| {
        b.iter_custom(|iters| {
            common::time_on_cpu(iters, || {
                let (pose, readings) = &samples[next % SAMPLES];
                next += 1;
                map.update(*pose, &sonars, readings).expect("a valid update");
            })
        });
    });
    group.finish();
    std::hint::black_box(map.log_odds());
}

fn map_update(c: &mut Criterion) {
    bench_case(c, "p2dx_8_cones_0.05m", 0.05, 0.9);
    bench_case(c, "p2dx_8_cones_0.05m_no_echo", 0.05, 0.0);
    bench_case(c, "p2dx_8_cones_0.1m", 0.1, 0.9);
}

criterion_group!(benches, map_update);
criterion_main!(benches);
