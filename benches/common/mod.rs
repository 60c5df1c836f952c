//! Helpers shared by the criterion benches.

use std::time::{Duration, Instant};

/// This thread's on-CPU time, where the OS reports it (Linux `/proc/thread-self/schedstat`).
pub fn cpu_time() -> Option<Duration> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    text.split_whitespace().next()?.parse::<u64>().ok().map(Duration::from_nanos)
}

/// Runs `f` `iters` times and returns the thread's CPU time for it (wall time where the OS has
/// no per-thread clock), so that other processes on a busy machine do not inflate the figure.
pub fn time_on_cpu(iters: u64, mut f: impl FnMut()) -> Duration {
    let (cpu0, wall0) = (cpu_time(), Instant::now());
    for _ in 0..iters {
        f();
    }
    match (cpu0, cpu_time()) {
        (Some(a), Some(b)) => b.saturating_sub(a),
        _ => wall0.elapsed(),
    }
}
