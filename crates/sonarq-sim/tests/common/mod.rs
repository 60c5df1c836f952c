//! Shared fixtures for the integration tests.

#![allow(dead_code, reason = "each test binary uses a different subset of the fixtures")]

use std::path::PathBuf;
use std::sync::Arc;

use sonarq_sim::{Env, Obstacle, Pose, World};

/// The shipped worlds folder (`<workspace>/worlds`).
pub fn worlds_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../worlds")
}

/// Every shipped `.toml` world, sorted by file name.
pub fn shipped_worlds() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(worlds_dir())
        .expect("worlds/ exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
}

/// Loads a shipped world by file name.
pub fn shipped(name: &str) -> Arc<World> {
    Arc::new(World::load(worlds_dir().join(name)).expect("shipped world loads"))
}

/// A closed axis-aligned rectangular room `[0, w] x [0, h]`, with an optional start pose.
pub fn room(w: f64, h: f64, start: Option<Pose>) -> Arc<World> {
    Arc::new(
        World::new(
            "room",
            vec![Obstacle::Wall { points: vec![[0.0, 0.0], [w, 0.0], [w, h], [0.0, h]], closed: true }],
            start,
        )
        .expect("valid room"),
    )
}

/// A 64-bit FNV-1a digest of f64 values by their bit patterns.
pub fn digest(values: impl IntoIterator<Item = f64>) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for v in values {
        for b in v.to_bits().to_le_bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    }
    h
}

/// A small deterministic generator for test action sequences (`SplitMix64`).
pub struct SplitMix(pub u64);

impl SplitMix {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// A uniform index below `n`.
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
}

/// Statistics of a random-policy run with recovery after every failure.
#[derive(Debug, Default, Clone, Copy)]
pub struct RandomRun {
    pub steps: usize,
    pub failures: usize,
    pub bumps: usize,
    pub recovery_moves: usize,
    pub max_recovery_moves: usize,
    pub external_resets: usize,
    pub unsafe_after_recovery: usize,
}

/// Runs `steps` uniformly random actions, recovering after each failure.
pub fn random_run(env: &mut Env, steps: usize, seed: u64) -> RandomRun {
    let mut rng = SplitMix(seed);
    let mut run = RandomRun::default();
    let m = env.num_actions();
    for _ in 0..steps {
        let outcome = env.step(rng.below(m)).expect("valid action, recovered env");
        run.steps += 1;
        if outcome.failure {
            run.failures += 1;
            run.bumps += usize::from(outcome.bumped);
            let rec = env.recover().expect("recovery succeeds");
            run.recovery_moves += rec.moves;
            run.max_recovery_moves = run.max_recovery_moves.max(rec.moves);
            run.external_resets += usize::from(rec.external_reset);
            if !env.is_safe(env.readings()) {
                run.unsafe_after_recovery += 1;
            }
        }
    }
    run
}

/// Distance along the unit ray `o + t d` to the nearest of `segs` (`[x1, y1, x2, y2]`), capped
/// at `max`: a plain reference for the sonar scan.
pub fn ray_to_segments(o: [f64; 2], d: [f64; 2], segs: &[[f64; 4]], max: f64) -> f64 {
    let mut best = max;
    for s in segs {
        let (ex, ey) = (s[2] - s[0], s[3] - s[1]);
        let den = d[0] * ey - d[1] * ex;
        if den.abs() < 1e-15 {
            continue;
        }
        let (wx, wy) = (s[0] - o[0], s[1] - o[1]);
        let t = (wx * ey - wy * ex) / den;
        let u = (wx * d[1] - wy * d[0]) / den;
        if t >= 0.0 && (-1e-12..=1.0 + 1e-12).contains(&u) {
            best = best.min(t);
        }
    }
    best
}
