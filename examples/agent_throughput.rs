//! Rust-native `Agent::step` throughput, printed as one JSON line, for `benches/compare.py`
//! (which runs it beside the NumPy learning step and `sonarq.Agent.step` from Python).
//!
//! One step is the NumPy script's learning step: coarse coding (eq. 12) of 8 sonar ranges, then
//! `Agent::step` (or `Agent::fail` with reward −1 every 211th step). The ranges are uniform
//! random in [0, 5] m, a pool of 4096 cycled through. After
//! a warm-up of 200 000 steps (steady state: traces flushed, weights settled), `--repeats`
//! timed runs of `--steps` steps each; the median is reported, by the thread's on-CPU time
//! (`/proc/thread-self/schedstat`, as the criterion benches on Linux) and by wall-clock time.
//!
//! Run: `cargo run --release --example agent_throughput -- --clusters 30 --steps 2000000`.

use std::hint::black_box;
use std::time::{Duration, Instant};

use anyhow::Result;
use clap::Parser;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sonarq::learn::{Agent, AgentConfig, CoarseCoder};

const WARM_UP_STEPS: usize = 200_000;
const FAIL_EVERY: usize = 211;
const POOL: usize = 4096;

/// Command-line options.
#[derive(Parser)]
struct Args {
    /// Kohonen clusters N.
    #[arg(long, default_value_t = 30)]
    clusters: usize,
    /// Steps per timed run.
    #[arg(long, default_value_t = 2_000_000)]
    steps: usize,
    /// Timed runs (the median is reported).
    #[arg(long, default_value_t = 5)]
    repeats: usize,
}

/// This thread's on-CPU time, where the OS reports it.
fn cpu_time() -> Option<Duration> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    text.split_whitespace().next()?.parse::<u64>().ok().map(Duration::from_nanos)
}

/// The median of `values` (which must not be empty).
fn median(values: &[f64]) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    sorted[sorted.len() / 2]
}

/// `steps` learning steps from step index `start`; returns the sum of the actions (kept alive).
fn run(
    agent: &mut Agent,
    coder: &CoarseCoder,
    ranges: &[[f64; 8]],
    start: usize,
    steps: usize,
) -> Result<usize> {
    let mut acc = 0;
    let mut x = [0.0; 8];
    for t in start..start + steps {
        coder.code_into(&ranges[t % ranges.len()], &mut x)?;
        if t % FAIL_EVERY == FAIL_EVERY - 1 {
            agent.fail(&x, -1.0)?;
        } else {
            acc += agent.step(&x, 0.0)?.action;
        }
    }
    Ok(acc)
}

fn main() -> Result<()> {
    let args = Args::parse();
    let coder = CoarseCoder::default();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut ranges = vec![[0.0; 8]; POOL];
    for r in ranges.iter_mut().flatten() {
        *r = rng.random_range(0.0..5.0);
    }
    let config = AgentConfig { n_clusters: args.clusters, ..AgentConfig::default() };
    let mut agent = Agent::new(config, 7)?;
    black_box(run(&mut agent, &coder, &ranges, 0, WARM_UP_STEPS)?);
    let mut t = WARM_UP_STEPS;
    let (mut wall, mut cpu) = (Vec::new(), Vec::new());
    for _ in 0..args.repeats.max(1) {
        let (cpu0, wall0) = (cpu_time(), Instant::now());
        black_box(run(&mut agent, &coder, &ranges, t, args.steps)?);
        let elapsed = wall0.elapsed();
        let on_cpu = match (cpu0, cpu_time()) {
            (Some(a), Some(b)) => b.saturating_sub(a),
            _ => elapsed,
        };
        wall.push(args.steps as f64 / elapsed.as_secs_f64());
        cpu.push(args.steps as f64 / on_cpu.as_secs_f64());
        t += args.steps;
    }
    let json = serde_json::json!({
        "clusters": args.clusters,
        "steps": args.steps,
        "cpu_steps_per_s": cpu,
        "wall_steps_per_s": wall,
        "median_cpu_steps_per_s": median(&cpu),
        "median_wall_steps_per_s": median(&wall),
    });
    println!("{json}");
    Ok(())
}
