//! Helpers shared by the criterion benches.

use std::time::Duration;

use cpu_time::ThreadTime;

/// Runs `f` `iters` times and returns the thread's CPU time for it (`CLOCK_THREAD_CPUTIME_ID`,
/// nanosecond resolution), so that other processes on a busy machine do not inflate the figure.
pub fn time_on_cpu(iters: u64, mut f: impl FnMut()) -> Duration {
    let start = ThreadTime::now();
    for _ in 0..iters {
        f();
    }
    start.elapsed()
}
