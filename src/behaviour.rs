//! What a run's robot did, in one word: the classes the wandering suite counts.
//!
//! From a run's figures (an `eval` run, typically: greedy, from the world's start pose):
//! 1. **stuck**: at least [`STUCK_FAILURES_PER_100M`] failures per 100 m driven (a run that fails
//!    without driving at all counts too) — pinned in a failure loop;
//! 2. **circle**: it visited fewer than min(10 % of the world's free 0.5 m cells,
//!    [`CIRCLE_MAX_CELLS`]) cells, or at most [`CIRCLE_TAIL_CELLS`] cells in its last 10 % of
//!    steps — turning on the spot, which the −1-only reward never punishes;
//! 3. **wander**: at most [`WANDER_FAILURES_PER_100M`] failures per 100 m, and not circling;
//! 4. **unreliable**: anything else (it moves about, but fails too often).

use serde::Serialize;
use sonarq_sim::MetricsSummary;

/// Failures per 100 m at and above which a run is `stuck`.
pub const STUCK_FAILURES_PER_100M: f64 = 100.0;
/// Failures per 100 m at and below which a run that is not circling is `wander`.
pub const WANDER_FAILURES_PER_100M: f64 = 0.1;
/// The cap of the circling rule's cell count (it is min(10 % of the free cells, this)).
pub const CIRCLE_MAX_CELLS: usize = 40;
/// At most this many cells visited in the last 10 % of a run is circling.
pub const CIRCLE_TAIL_CELLS: usize = 4;

/// A run's class; see the module docs for the rules.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Behaviour {
    /// Few failures, and it covers ground.
    Wander,
    /// It stays in a few cells.
    Circle,
    /// It fails on most steps, in place.
    Stuck,
    /// It moves about but fails too often to count as wandering.
    Unreliable,
}

impl Behaviour {
    /// The class of a run with whole-run figures `total` and last-10 % figures `tail`.
    pub fn of(total: &MetricsSummary, tail: Option<&MetricsSummary>) -> Self {
        let failing_in_place = total.failures > 0 && total.distance_m <= 0.0;
        if failing_in_place || total.failures_per_100m >= STUCK_FAILURES_PER_100M {
            return Self::Stuck;
        }
        let few_cells = total.visited_cells < (total.free_cells / 10).min(CIRCLE_MAX_CELLS);
        let tail_in_place = tail.is_some_and(|t| t.steps > 0 && t.visited_cells <= CIRCLE_TAIL_CELLS);
        if few_cells || tail_in_place {
            Self::Circle
        } else if total.failures_per_100m <= WANDER_FAILURES_PER_100M {
            Self::Wander
        } else {
            Self::Unreliable
        }
    }

    /// The class's name, as in `summary.json`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Wander => "wander",
            Self::Circle => "circle",
            Self::Stuck => "stuck",
            Self::Unreliable => "unreliable",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn figures(distance_m: f64, failures: u64, visited_cells: usize, free_cells: usize) -> MetricsSummary {
        MetricsSummary {
            steps: 1000,
            distance_m,
            failures,
            visited_cells,
            free_cells,
            failures_per_100m: if distance_m > 0.0 { 100.0 * failures as f64 / distance_m } else { 0.0 },
            ..MetricsSummary::default()
        }
    }

    #[test]
    fn the_four_classes_follow_the_documented_rules() {
        let tail = figures(100.0, 0, 10, 500);
        assert_eq!(
            Behaviour::of(&figures(2000.0, 2, 60, 500), Some(&tail)),
            Behaviour::Wander,
            "0.1 / 100 m"
        );
        assert_eq!(Behaviour::of(&figures(2000.0, 3, 60, 500), Some(&tail)), Behaviour::Unreliable);
        assert_eq!(Behaviour::of(&figures(2000.0, 0, 39, 500), Some(&tail)), Behaviour::Circle, "< 40 cells");
        assert_eq!(
            Behaviour::of(&figures(2000.0, 0, 9, 100), Some(&tail)),
            Behaviour::Circle,
            "< 10 % of 100"
        );
        assert_eq!(Behaviour::of(&figures(2000.0, 0, 10, 100), Some(&tail)), Behaviour::Wander);
        let still = figures(10.0, 0, 4, 500);
        assert_eq!(Behaviour::of(&figures(2000.0, 0, 200, 500), Some(&still)), Behaviour::Circle, "tail");
        assert_eq!(Behaviour::of(&figures(20.0, 20, 3, 500), Some(&tail)), Behaviour::Stuck, "100 / 100 m");
        assert_eq!(
            Behaviour::of(&figures(0.0, 5, 1, 500), None),
            Behaviour::Stuck,
            "failing without driving"
        );
        assert_eq!(Behaviour::of(&figures(0.0, 0, 1, 500), None), Behaviour::Circle, "standing still");
    }
}
