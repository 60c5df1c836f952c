//! [`GoalStats`]: what a run of the goal task adds up — reaches, time-outs, failures per goal and
//! SPL (success weighted by path length, Anderson et al. 2018: the mean over goals of
//! `success · shortest / max(driven, shortest)`) — and the [`GoalSummary`] it reports.

use serde::{Deserialize, Serialize};

/// How one goal ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GoalEnd {
    /// The robot came within `goal_radius_m`.
    Reached,
    /// Its `steps_per_goal` were spent.
    TimedOut,
    /// The robot was placed elsewhere (an external reset, a restart, another world).
    Abandoned,
}

/// One finished goal.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FinishedGoal {
    /// How it ended.
    pub end: GoalEnd,
    /// Where it was, metres.
    pub position: [f64; 2],
    /// Policy steps spent on it.
    pub steps: usize,
    /// Path driven while it was the goal (policy steps and recoveries), metres.
    pub driven_m: f64,
    /// The shortest path from where it was given to it, metres ([`crate::goal::PathGrid`]).
    pub shortest_m: f64,
    /// Failures while it was the goal.
    pub failures: usize,
}

impl FinishedGoal {
    /// This goal's term of SPL: `shortest / max(driven, shortest)` when reached (1 when both
    /// are 0), else 0.
    pub fn spl(&self) -> f64 {
        if self.end != GoalEnd::Reached {
            return 0.0;
        }
        let longer = self.driven_m.max(self.shortest_m);
        if longer > 0.0 { self.shortest_m / longer } else { 1.0 }
    }
}

/// Running totals over finished goals (the goal in progress when a run ends is not counted).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct GoalStats {
    /// Goals finished, whatever the end.
    pub attempted: u64,
    /// Goals reached.
    pub reached: u64,
    /// Goals timed out.
    pub timeouts: u64,
    /// Goals abandoned because the robot was placed elsewhere.
    pub abandoned: u64,
    /// Failures during finished goals.
    pub failures: u64,
    /// Policy steps of the reached goals.
    pub reached_steps: u64,
    /// Sum of the finished goals' SPL terms.
    pub spl_sum: f64,
}

impl GoalStats {
    /// Adds one finished goal.
    pub fn add(&mut self, goal: &FinishedGoal) {
        self.attempted += 1;
        match goal.end {
            GoalEnd::Reached => {
                self.reached += 1;
                self.reached_steps += goal.steps as u64;
            }
            GoalEnd::TimedOut => self.timeouts += 1,
            GoalEnd::Abandoned => self.abandoned += 1,
        }
        self.failures += goal.failures as u64;
        self.spl_sum += goal.spl();
    }

    /// Adds another run's totals (several worlds of one run).
    pub fn merge(&mut self, other: &GoalStats) {
        self.attempted += other.attempted;
        self.reached += other.reached;
        self.timeouts += other.timeouts;
        self.abandoned += other.abandoned;
        self.failures += other.failures;
        self.reached_steps += other.reached_steps;
        self.spl_sum += other.spl_sum;
    }

    /// The totals as rates (`summary.json`'s `goal`).
    pub fn summary(&self) -> GoalSummary {
        let per = |x: f64, n: u64| if n == 0 { 0.0 } else { x / n as f64 };
        GoalSummary {
            goals_attempted: self.attempted,
            goals_reached: self.reached,
            success_rate: per(self.reached as f64, self.attempted),
            timeouts: self.timeouts,
            abandoned: self.abandoned,
            failures: self.failures,
            failures_per_goal: per(self.failures as f64, self.attempted),
            mean_steps_per_reached_goal: per(self.reached_steps as f64, self.reached),
            spl: per(self.spl_sum, self.attempted),
        }
    }
}

/// The goal task's results, as `summary.json` writes them under `goal` (rates are 0 when
/// nothing was counted).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GoalSummary {
    /// Goals finished (reached, timed out or abandoned).
    pub goals_attempted: u64,
    /// Goals reached.
    pub goals_reached: u64,
    /// `goals_reached / goals_attempted`.
    pub success_rate: f64,
    /// Goals whose step budget ran out.
    pub timeouts: u64,
    /// Goals given up because the robot was placed elsewhere.
    pub abandoned: u64,
    /// Failures during finished goals.
    pub failures: u64,
    /// `failures / goals_attempted`.
    pub failures_per_goal: f64,
    /// Mean policy steps of a reached goal.
    pub mean_steps_per_reached_goal: f64,
    /// Success weighted by path length, over finished goals.
    pub spl: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn goal(end: GoalEnd, driven_m: f64, shortest_m: f64) -> FinishedGoal {
        FinishedGoal { end, position: [0.0, 0.0], steps: 10, driven_m, shortest_m, failures: 1 }
    }

    #[test]
    fn spl_is_shortest_over_the_longer_of_driven_and_shortest_for_reached_goals_only() {
        assert_eq!(goal(GoalEnd::Reached, 8.0, 4.0).spl(), 0.5);
        assert_eq!(
            goal(GoalEnd::Reached, 3.9, 4.0).spl(),
            1.0,
            "driving less than the path (radius) caps at 1"
        );
        assert_eq!(goal(GoalEnd::TimedOut, 4.0, 4.0).spl(), 0.0);
        assert_eq!(goal(GoalEnd::Reached, 0.0, 0.0).spl(), 1.0);
        let mut s = GoalStats::default();
        for g in [
            goal(GoalEnd::Reached, 8.0, 4.0),
            goal(GoalEnd::TimedOut, 1.0, 4.0),
            goal(GoalEnd::Abandoned, 1.0, 2.0),
            goal(GoalEnd::Reached, 2.0, 2.0),
        ] {
            s.add(&g);
        }
        let m = s.summary();
        assert_eq!(
            (m.goals_attempted, m.goals_reached, m.timeouts, m.abandoned, m.failures),
            (4, 2, 1, 1, 4)
        );
        assert_eq!((m.success_rate, m.failures_per_goal, m.mean_steps_per_reached_goal), (0.5, 1.0, 10.0));
        assert!((m.spl - 1.5 / 4.0).abs() < 1e-12, "{m:?}");
        let mut twice = s;
        twice.merge(&s);
        assert_eq!(twice.summary().spl, m.spl, "merging keeps the rates");
        assert_eq!(GoalStats::default().summary().success_rate, 0.0, "nothing counted: rates are 0");
    }
}
