//! Agent update throughput: one `Agent::step` (winner search, Q update, trace decay, Kohonen
//! update) in steady state, after a long warm-up, so that a trace slowdown would show.
//!
//! Times are the bench thread's CPU time (see `common`), so a busy machine does not inflate them.
//!
//! Run: `cargo bench --bench agent_update`.

mod common;

use std::hint::black_box;

use criterion::{BatchSize, BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sonarq_learn::{Agent, AgentConfig, CoarseCoder};

const WARM_UP_STEPS: usize = 200_000;
const FAIL_EVERY: usize = 211;

/// Coded inputs from random sonar ranges in [0, 5] m, as a corridor run produces them.
fn inputs(n: usize) -> Vec<[f64; 8]> {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let coder = CoarseCoder::default();
    (0..n)
        .map(|_| {
            let mut x = [0.0; 8];
            for (i, v) in x.iter_mut().enumerate() {
                *v = coder.code_one(i, rng.random_range(0.0..5.0)).expect("finite range");
            }
            x
        })
        .collect()
}

/// Advances `agent` through `steps` inputs, failing every `FAIL_EVERY` steps.
fn run(agent: &mut Agent, xs: &[[f64; 8]], start: usize, steps: usize) -> usize {
    let mut acc = 0;
    for t in start..start + steps {
        let x = &xs[t % xs.len()];
        if t % FAIL_EVERY == FAIL_EVERY - 1 {
            agent.fail(x, -1.0).expect("valid input");
        } else {
            acc += agent.step(x, 0.0).expect("valid input").action;
        }
    }
    acc
}

fn warmed(n_clusters: usize, xs: &[[f64; 8]], steps: usize) -> Agent {
    let config = AgentConfig { n_clusters, ..AgentConfig::default() };
    let mut agent = Agent::new(config, 7).expect("valid config");
    run(&mut agent, xs, 0, steps);
    agent
}

fn agent_step(c: &mut Criterion) {
    let xs = inputs(4096);
    let mut group = c.benchmark_group("agent_step");
    group.throughput(Throughput::Elements(1));
    for n in [20, 30, 100, 1000] {
        let mut agent = warmed(n, &xs, WARM_UP_STEPS);
        let mut t = WARM_UP_STEPS;
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter_custom(|iters| {
                common::time_on_cpu(iters, || {
                    t += 1;
                    black_box(run(&mut agent, &xs, t, 1));
                })
            });
        });
    }
    group.finish();
}

/// 1000 steps of a fresh agent against 1000 steps of one that already took 10⁵.
fn agent_aging(c: &mut Criterion) {
    let xs = inputs(4096);
    let mut group = c.benchmark_group("agent_aging");
    group.throughput(Throughput::Elements(1000));
    for (id, warm) in [("first_1k", 0), ("after_100k", 100_000)] {
        let agent = warmed(30, &xs, warm);
        group.bench_function(id, |b| {
            b.iter_batched_ref(
                || agent.clone(),
                |a| black_box(run(a, &xs, warm, 1000)),
                BatchSize::SmallInput,
            );
        });
    }
    group.finish();
}

criterion_group!(benches, agent_step, agent_aging);
criterion_main!(benches);
