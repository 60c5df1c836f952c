//! [`Throttle`]: holds a watched run to its [`LiveRate`] and picks the steps the live view
//! publishes, at most [`MAX_PUBLISH_HZ`] a second.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use super::config::{LiveRate, MAX_PUBLISH_HZ};

/// Longest single sleep, so that a stop request (Ctrl-C) is seen within this long.
const SLEEP_SLICE: Duration = Duration::from_millis(50);
/// A loop this far behind its schedule (a slow step, a suspended process) starts a new schedule
/// from where it is instead of racing to catch up.
const MAX_LAG: Duration = Duration::from_millis(250);

/// Paces the loop and picks the published steps. Pure wall-clock bookkeeping: no effect on what
/// the run computes.
#[derive(Debug, Clone)]
pub struct Throttle {
    /// Wall-clock time per step, for a paced rate.
    period: Option<Duration>,
    /// A paced rate publishes the steps that are multiples of this.
    stride: u64,
    /// The schedule: step `anchor.1` was due at `anchor.0`.
    anchor: Option<(Instant, u64)>,
    /// When the last step was picked (the unpaced rate's gate).
    last_pick: Option<Instant>,
    /// When the last row was picked.
    last_row: Option<Instant>,
}

impl Throttle {
    /// A throttle for `rate`; `actions_per_second` is the log's clock (what real time means).
    /// `rate` must be valid ([`super::LiveConfig::validate`]).
    pub fn new(rate: LiveRate, actions_per_second: f64) -> Self {
        let steps_per_second = rate.steps_per_second(actions_per_second);
        let period = steps_per_second
            .filter(|r| r.is_finite() && *r > 0.0)
            .and_then(|r| Duration::try_from_secs_f64(1.0 / r).ok());
        let stride = steps_per_second.map_or(1, |r| (r / MAX_PUBLISH_HZ).ceil().max(1.0) as u64);
        Self { period, stride, anchor: None, last_pick: None, last_row: None }
    }

    /// Wall-clock time per step the loop is held to (`None`: unpaced, [`LiveRate::Max`]).
    pub fn period(&self) -> Option<Duration> {
        self.period
    }

    /// A paced rate publishes every this many steps (1 when unpaced: the gate is time).
    pub fn stride(&self) -> u64 {
        self.stride
    }

    /// Waits until policy step `step` is due — the first step paced is due at once, the next
    /// one period later — and returns early once `stop` is set. Unpaced: returns at once.
    pub fn pace(&mut self, step: u64, stop: &AtomicBool) {
        let Some(period) = self.period else { return };
        let now = Instant::now();
        let (start, first) = *self.anchor.get_or_insert((now, step));
        let ahead = u32::try_from(step.saturating_sub(first)).ok();
        let Some(due) = ahead.and_then(|n| period.checked_mul(n)).and_then(|d| start.checked_add(d)) else {
            self.anchor = Some((now, step));
            return;
        };
        if now > due + MAX_LAG {
            self.anchor = Some((now, step));
            return;
        }
        while !stop.load(Ordering::Relaxed) {
            let left = due.saturating_duration_since(Instant::now());
            if left.is_zero() {
                break;
            }
            std::thread::sleep(left.min(SLEEP_SLICE));
        }
    }

    /// Whether policy step `step` is one to publish: a paced rate picks the multiples of
    /// [`Self::stride`]; the unpaced one picks a step when 1/30 s has passed since the last pick.
    pub fn picks(&mut self, step: u64) -> bool {
        if self.period.is_some() {
            return step.is_multiple_of(self.stride);
        }
        gate_at(&mut self.last_pick, Instant::now())
    }

    /// Whether a message that comes at no fixed rate (a window's metrics) goes out now: at most
    /// [`MAX_PUBLISH_HZ`] a second when unpaced, always when paced (windows are then far apart).
    pub fn picks_row(&mut self) -> bool {
        if self.period.is_some() {
            return true;
        }
        gate_at(&mut self.last_row, Instant::now())
    }
}

/// Opens (and records `now` in `last`) when `last` is unset or 1/[`MAX_PUBLISH_HZ`] s old.
fn gate_at(last: &mut Option<Instant>, now: Instant) -> bool {
    let min_gap = Duration::from_secs_f64(1.0 / MAX_PUBLISH_HZ);
    let open = last.is_none_or(|t| now.saturating_duration_since(t) >= min_gap);
    if open {
        *last = Some(now);
    }
    open
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn real_time_is_paced_at_the_log_clock_and_publishes_every_step() {
        let t = Throttle::new(LiveRate::Realtime, 10.0);
        assert_eq!(t.period(), Some(Duration::from_millis(100)));
        assert_eq!(t.stride(), 1, "10 steps a second are all published");
        let mut t = t;
        assert!((0..5).all(|s| t.picks(s)));
    }

    #[test]
    fn fast_paced_rates_publish_at_most_thirty_steps_a_second() {
        for (rate, stride) in [(30.0, 1), (31.0, 2), (100.0, 4), (1e5, 3334)] {
            let mut t = Throttle::new(LiveRate::StepsPerSecond(rate), 10.0);
            assert_eq!(t.stride(), stride, "rate {rate}");
            let picked = (0..stride * 10).filter(|&s| t.picks(s)).count();
            assert_eq!(picked, 10, "rate {rate}: one step in {stride}");
            assert!(rate / stride as f64 <= MAX_PUBLISH_HZ);
        }
    }

    #[test]
    fn max_is_unpaced_and_gates_on_time() {
        let mut t = Throttle::new(LiveRate::Max, 10.0);
        assert_eq!(t.period(), None);
        t.pace(1_000_000, &AtomicBool::new(false));
        assert!(t.picks(0), "the first step goes out");
        let start = Instant::now();
        let mut last = Some(start);
        assert!(!gate_at(&mut last, start + Duration::from_millis(10)), "10 ms later: held back");
        assert!(gate_at(&mut last, start + Duration::from_millis(34)), "1/30 s later: out");
        assert_eq!(last, Some(start + Duration::from_millis(34)));
    }

    #[test]
    fn a_set_stop_flag_ends_the_wait() {
        let mut t = Throttle::new(LiveRate::StepsPerSecond(1e-3), 10.0);
        let stop = AtomicBool::new(true);
        t.pace(0, &stop);
        // Step 1 is due in 1000 s; the stop flag returns at once (a hang would time the test out).
        t.pace(1, &stop);
    }

    #[test]
    fn paced_rows_always_go_out() {
        let mut t = Throttle::new(LiveRate::Realtime, 10.0);
        assert!((0..5).all(|_| t.picks_row()));
        let mut t = Throttle::new(LiveRate::Max, 10.0);
        assert!(t.picks_row(), "unpaced: the first row goes out (later ones: `gate_at`)");
    }
}
