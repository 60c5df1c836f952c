//! Load time, size and `Env::step` throughput of world files, for the figures in
//! `worlds/README.md`: `cargo run --release -p sonarq-sim --example import_timing -- FILE...`

use std::sync::Arc;
use std::time::Instant;

use sonarq_sim::{Env, EnvConfig, SimError, World};

fn main() -> Result<(), SimError> {
    for path in std::env::args().skip(1) {
        let t = Instant::now();
        let world = World::load(&path)?;
        let load_ms = t.elapsed().as_secs_f64() * 1e3;
        let world = Arc::new(world);
        let mut env = Env::new(world.clone(), EnvConfig::default(), 1)?;
        env.reset()?;
        let steps = 20_000;
        // A fixed pseudo-random action sequence (an LCG), the same for every world.
        let mut state: u32 = 12_345;
        let t = Instant::now();
        for _ in 0..steps {
            state = state.wrapping_mul(1_103_515_245).wrapping_add(12_345);
            if env.step((state >> 16) as usize % 3)?.failure {
                env.recover()?;
            }
        }
        let step_us = t.elapsed().as_secs_f64() * 1e6 / f64::from(steps);
        println!(
            "{path}: loaded in {load_ms:.1} ms, {} obstacles, {} segments, {} colliders; \
             env.step {step_us:.2} µs (recoveries included)",
            world.obstacles().len(),
            world.segments().len(),
            world.collider_count()
        );
    }
    Ok(())
}
