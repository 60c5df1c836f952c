//! The log's simulated clock.
//!
//! Log time is *simulated* time: policy step `s` is logged at `(s + 1) · dt` with
//! `dt = round(1e9 / actions_per_second)` ns; the scene is at t = 0. The robot's pose after
//! recovery move `k` of `n` that followed step `s` is logged between step `s` and step `s + 1`, at
//! `(s + 1) · dt + (k + 1) · dt / (n + 1)`. On each channel log times strictly increase: a message
//! that would share (or precede) the previous one's time on its channel is moved 1 ns after it.

/// Simulated time of policy steps and recovery moves, in nanoseconds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SimClock {
    step_ns: u64,
}

impl SimClock {
    /// A clock with `step_ns` simulated nanoseconds per policy step.
    pub fn new(step_ns: u64) -> Self {
        Self { step_ns }
    }

    /// Simulated nanoseconds per policy step.
    pub fn step_ns(&self) -> u64 {
        self.step_ns
    }

    /// Log time of policy step `step`, ns: `(step + 1) · dt`.
    pub fn step_time_ns(&self, step: u64) -> u64 {
        step.saturating_add(1).saturating_mul(self.step_ns)
    }

    /// Log time of the pose after recovery move `k` (from 0) of the `moves` that followed step
    /// `step`: strictly between that step's time and the next step's whenever `moves < dt`.
    pub fn recovery_time_ns(&self, step: u64, k: usize, moves: usize) -> u64 {
        let part = u128::from(self.step_ns) * (k as u128 + 1) / (moves as u128 + 1);
        self.step_time_ns(step).saturating_add(u64::try_from(part).unwrap_or(u64::MAX))
    }
}

/// `desired`, or 1 ns after `last` if `desired` is not later: the next time on a channel whose
/// previous message was at `last`.
pub(crate) fn strictly_after(last: Option<u64>, desired: u64) -> u64 {
    match last {
        Some(last) if desired <= last => last.saturating_add(1),
        _ => desired,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_are_one_dt_apart_starting_one_dt_after_the_scene() {
        let c = SimClock::new(100_000_000);
        assert_eq!(c.step_time_ns(0), 100_000_000, "step 0 at 0.1 s");
        assert_eq!(c.step_time_ns(9), 1_000_000_000, "step 9 at 1 s");
        assert_eq!(c.step_time_ns(u64::MAX), u64::MAX, "saturates");
    }

    #[test]
    fn recovery_moves_fall_strictly_between_two_steps() {
        let c = SimClock::new(100_000_000);
        let times: Vec<u64> = (0..3).map(|k| c.recovery_time_ns(4, k, 3)).collect();
        assert_eq!(times, vec![525_000_000, 550_000_000, 575_000_000], "dt / 4 apart");
        assert!(times[0] > c.step_time_ns(4) && times[2] < c.step_time_ns(5), "between the steps");
    }

    #[test]
    fn a_time_that_is_not_later_moves_one_ns_past_the_last() {
        assert_eq!(strictly_after(None, 5), 5);
        assert_eq!(strictly_after(Some(4), 5), 5);
        assert_eq!(strictly_after(Some(5), 5), 6);
        assert_eq!(strictly_after(Some(9), 5), 10);
        assert_eq!(strictly_after(Some(u64::MAX), 0), u64::MAX, "saturates");
    }
}
