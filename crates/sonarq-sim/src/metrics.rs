//! Run metrics as DESIGN.md "Training runs" defines them: distance, failures, collisions,
//! danger-zone failures, external resets, mean distance between failures, coverage, and the
//! rates derived from them; and what the failure-loop escape ([`crate::escape`]) did. Failures
//! count every failure, those of escape manoeuvres included (also counted on their own). [`MetricsSummary`] is the one shape these figures take everywhere
//! (`summary.json`, each `metrics.csv` row, the `/metrics` topic).

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::env::StepOutcome;
use crate::pose::Pose;
use crate::recovery::RecoveryOutcome;
use crate::world::World;

/// Which of a world's free cells (its [`FreeGrid`](crate::FreeGrid), 0.5 m) the robot's centre
/// has visited.
#[derive(Debug, Clone)]
pub struct Coverage {
    world: Arc<World>,
    visited: Vec<bool>,
    visited_count: usize,
}

impl Coverage {
    /// Nothing visited yet, over `world`'s free grid.
    pub fn new(world: Arc<World>) -> Self {
        let (nx, ny) = world.free_grid().dims();
        Self { world, visited: vec![false; nx * ny], visited_count: 0 }
    }

    /// Marks the cell under (`x`, `y`) visited (ignored off the free region).
    pub fn visit(&mut self, x: f64, y: f64) {
        let grid = self.world.free_grid();
        let Some(i) = grid.cell_of(x, y) else {
            return;
        };
        if grid.is_free(i)
            && let Some(v) = self.visited.get_mut(i)
            && !*v
        {
            *v = true;
            self.visited_count += 1;
        }
    }

    /// Free cells visited so far.
    pub fn visited_cells(&self) -> usize {
        self.visited_count
    }

    /// Free cells of the world.
    pub fn free_cells(&self) -> usize {
        self.world.free_grid().free_count()
    }

    /// Visited fraction of the free cells, in [0, 1] (0 for a world with no free cell).
    pub fn fraction(&self) -> f64 {
        match self.free_cells() {
            0 => 0.0,
            n => self.visited_count as f64 / n as f64,
        }
    }

    /// Forgets every visit.
    pub fn clear(&mut self) {
        self.visited.fill(false);
        self.visited_count = 0;
    }
}

/// The figures of a run or of one window of it, as plain data (for CSV / JSON).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct MetricsSummary {
    /// Policy steps.
    pub steps: u64,
    /// Path length driven by policy actions, metres (recovery moves excluded).
    pub distance_m: f64,
    /// Failures: bumper plus danger zone, of policy steps and of escape moves.
    pub failures: u64,
    /// Failures in which the bumper fired.
    pub collisions: u64,
    /// Failures from the danger zone alone (no bumper): `failures = collisions + danger_zone`.
    pub danger_zone: u64,
    /// Collisions in which a mover ran into the robot ([`crate::movers`]; part of `collisions`).
    #[serde(default)]
    pub mover_collisions: u64,
    /// Recoveries that gave up and placed the robot at a random free pose.
    pub external_resets: u64,
    /// Recovery moves executed.
    pub recovery_moves: u64,
    /// Escape manoeuvres run.
    pub escapes: u64,
    /// Escapes that placed the robot at a random free pose instead of a manoeuvre.
    pub escape_resets: u64,
    /// Failures of escape moves (part of `failures` too).
    pub escape_failures: u64,
    /// Escape manoeuvre moves executed.
    pub escape_moves: u64,
    /// `distance_m / max(failures, 1)`.
    pub mean_distance_between_failures_m: f64,
    /// Fraction of the world's free cells the robot's centre visited.
    pub coverage: f64,
    /// Free 0.5 m cells the robot's centre visited.
    pub visited_cells: usize,
    /// The world's free 0.5 m cells (those reachable from the start).
    pub free_cells: usize,
    /// `100 · failures / distance_m` (0 when nothing was driven).
    pub failures_per_100m: f64,
    /// `1000 · failures / steps` (0 with no step): meaningful even for a pinned robot that
    /// drives almost no distance.
    pub failures_per_1000_steps: f64,
}

/// An accumulator of [`MetricsSummary`] figures; keep one for the whole run and one per
/// window (call [`RunMetrics::clear`] at each window's end).
///
/// A run over several worlds keeps one coverage grid per world ([`RunMetrics::over`]); steps
/// count towards the world [`RunMetrics::select`]ed last, and the summary's cells are summed
/// over every world.
#[derive(Debug, Clone)]
pub struct RunMetrics {
    steps: u64,
    distance_m: f64,
    failures: u64,
    collisions: u64,
    danger_zone: u64,
    mover_collisions: u64,
    external_resets: u64,
    recovery_moves: u64,
    escapes: u64,
    escape_resets: u64,
    escape_failures: u64,
    escape_moves: u64,
    coverage: Vec<Coverage>,
    current: usize,
}

impl RunMetrics {
    /// An empty accumulator over `world`.
    pub fn new(world: Arc<World>) -> Self {
        Self::over(&[world])
    }

    /// An empty accumulator over several worlds (the first selected).
    pub fn over(worlds: &[Arc<World>]) -> Self {
        Self {
            steps: 0,
            distance_m: 0.0,
            failures: 0,
            collisions: 0,
            danger_zone: 0,
            mover_collisions: 0,
            external_resets: 0,
            recovery_moves: 0,
            escapes: 0,
            escape_resets: 0,
            escape_failures: 0,
            escape_moves: 0,
            coverage: worlds.iter().map(|w| Coverage::new(Arc::clone(w))).collect(),
            current: 0,
        }
    }

    /// Counts what follows towards world `index` (of those given to [`RunMetrics::over`];
    /// ignored if out of range).
    pub fn select(&mut self, index: usize) {
        if index < self.coverage.len() {
            self.current = index;
        }
    }

    fn visit(&mut self, pose: Pose) {
        if let Some(c) = self.coverage.get_mut(self.current) {
            c.visit(pose.x, pose.y);
        }
    }

    /// Adds one policy step that ended at `pose`.
    pub fn record_step(&mut self, outcome: &StepOutcome, pose: Pose) {
        self.steps += 1;
        self.distance_m += outcome.distance_m;
        if outcome.failure {
            self.failures += 1;
            self.mover_collisions += u64::from(outcome.mover_collision);
            if outcome.bumped {
                self.collisions += 1;
            } else {
                self.danger_zone += 1;
            }
        }
        self.visit(pose);
    }

    /// Adds one recovery that ended at `pose`, with the escape it ran (its failures count as
    /// failures: collisions when the bumper fired, danger zone otherwise).
    pub fn record_recovery(&mut self, outcome: &RecoveryOutcome, pose: Pose) {
        self.recovery_moves += outcome.moves as u64;
        self.external_resets += u64::from(outcome.external_reset);
        self.escapes += u64::from(outcome.escaped);
        self.escape_resets += u64::from(outcome.escape_reset);
        self.escape_moves += outcome.escape_moves as u64;
        let failed = outcome.escape_failures as u64;
        let bumped = (outcome.escape_collisions as u64).min(failed);
        self.escape_failures += failed;
        self.failures += failed;
        self.collisions += bumped;
        self.danger_zone += failed - bumped;
        self.visit(pose);
    }

    /// `distance_m / max(failures, 1)`.
    pub fn mean_distance_between_failures_m(&self) -> f64 {
        self.distance_m / self.failures.max(1) as f64
    }

    /// The coverage tracker of the selected world (`None` for an accumulator over no world).
    pub fn coverage(&self) -> Option<&Coverage> {
        self.coverage.get(self.current)
    }

    /// The figures so far.
    pub fn summary(&self) -> MetricsSummary {
        let visited: usize = self.coverage.iter().map(Coverage::visited_cells).sum();
        let free: usize = self.coverage.iter().map(Coverage::free_cells).sum();
        MetricsSummary {
            steps: self.steps,
            distance_m: self.distance_m,
            failures: self.failures,
            collisions: self.collisions,
            danger_zone: self.danger_zone,
            mover_collisions: self.mover_collisions,
            external_resets: self.external_resets,
            recovery_moves: self.recovery_moves,
            escapes: self.escapes,
            escape_resets: self.escape_resets,
            escape_failures: self.escape_failures,
            escape_moves: self.escape_moves,
            mean_distance_between_failures_m: self.mean_distance_between_failures_m(),
            coverage: if free == 0 { 0.0 } else { visited as f64 / free as f64 },
            visited_cells: visited,
            free_cells: free,
            failures_per_100m: rate(self.failures, self.distance_m / 100.0),
            failures_per_1000_steps: rate(self.failures, self.steps as f64 / 1000.0),
        }
    }

    /// Starts over (counts and coverage).
    pub fn clear(&mut self) {
        self.steps = 0;
        self.distance_m = 0.0;
        self.failures = 0;
        self.collisions = 0;
        self.danger_zone = 0;
        self.mover_collisions = 0;
        self.external_resets = 0;
        self.recovery_moves = 0;
        self.escapes = 0;
        self.escape_resets = 0;
        self.escape_failures = 0;
        self.escape_moves = 0;
        self.coverage.iter_mut().for_each(Coverage::clear);
    }
}

/// `count / per`, 0 when `per` is not positive.
fn rate(count: u64, per: f64) -> f64 {
    if per > 0.0 { count as f64 / per } else { 0.0 }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Obstacle;

    fn world() -> Arc<World> {
        Arc::new(
            World::new(
                "2x1",
                vec![Obstacle::Wall {
                    points: vec![[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]],
                    closed: true,
                }],
                Some(Pose::new(0.5, 0.5, 0.0)),
            )
            .expect("valid"),
        )
    }

    #[test]
    fn coverage_counts_each_free_cell_once() {
        let mut c = Coverage::new(world());
        assert_eq!(c.free_cells(), 8, "2 x 1 m of 0.5 m cells");
        c.visit(0.1, 0.1);
        c.visit(0.2, 0.2);
        assert_eq!(c.visited_cells(), 1);
        c.visit(1.9, 0.9);
        assert!((c.fraction() - 0.25).abs() < 1e-12);
        c.visit(-3.0, 0.5);
        c.visit(f64::NAN, 0.5);
        assert_eq!(c.visited_cells(), 2, "off-grid and NaN visits are ignored");
        c.clear();
        assert_eq!(c.visited_cells(), 0);
    }

    #[test]
    fn several_worlds_sum_their_cells_and_count_steps_where_selected() {
        let (a, b) = (world(), world());
        let mut m = RunMetrics::over(&[a, b]);
        let ok = StepOutcome { distance_m: 0.1, ..StepOutcome::default() };
        m.record_step(&ok, Pose::new(0.5, 0.5, 0.0));
        m.select(1);
        m.record_step(&ok, Pose::new(0.5, 0.5, 0.0));
        m.record_step(&ok, Pose::new(1.5, 0.5, 0.0));
        let s = m.summary();
        assert_eq!(
            (s.steps, s.visited_cells, s.free_cells),
            (3, 3, 16),
            "the same cell of two worlds is two cells"
        );
        assert!((s.coverage - 3.0 / 16.0).abs() < 1e-12);
        m.select(7);
        assert_eq!(
            m.coverage().map(Coverage::visited_cells),
            Some(2),
            "an unknown index keeps the selection"
        );
    }

    #[test]
    fn summary_follows_the_design_definitions() {
        let mut m = RunMetrics::new(world());
        let ok = StepOutcome { distance_m: 0.1, ..StepOutcome::default() };
        let bump = StepOutcome {
            reward: -1.0,
            failure: true,
            bumped: true,
            danger: true,
            distance_m: 0.05,
            ..StepOutcome::default()
        };
        let danger = StepOutcome {
            reward: -1.0,
            failure: true,
            bumped: false,
            danger: true,
            distance_m: 0.1,
            ..StepOutcome::default()
        };
        for o in [ok, ok, bump, danger] {
            m.record_step(&o, Pose::new(0.5, 0.5, 0.0));
        }
        m.record_recovery(
            &RecoveryOutcome { moves: 3, external_reset: true, ..RecoveryOutcome::default() },
            Pose::new(1.5, 0.5, 0.0),
        );
        let s = m.summary();
        assert_eq!((s.steps, s.failures, s.collisions, s.danger_zone), (4, 2, 1, 1));
        assert_eq!((s.external_resets, s.recovery_moves), (1, 3));
        assert!((s.distance_m - 0.35).abs() < 1e-12);
        assert!((s.mean_distance_between_failures_m - 0.175).abs() < 1e-12);
        assert!((s.coverage - 2.0 / 8.0).abs() < 1e-12);
        assert_eq!((s.visited_cells, s.free_cells), (2, 8));
        assert!((s.failures_per_100m - 100.0 * 2.0 / 0.35).abs() < 1e-9);
        assert!((s.failures_per_1000_steps - 500.0).abs() < 1e-12);
        assert_eq!((s.escapes, s.escape_resets, s.escape_failures, s.escape_moves), (0, 0, 0, 0));
        m.clear();
        let cleared = m.summary();
        assert_eq!(cleared, MetricsSummary { free_cells: 8, ..MetricsSummary::default() });
        assert_eq!(
            (cleared.failures_per_100m, cleared.failures_per_1000_steps),
            (0.0, 0.0),
            "no division by 0"
        );
    }

    #[test]
    fn escape_failures_count_as_failures_and_on_their_own() {
        let mut m = RunMetrics::new(world());
        let bump = StepOutcome {
            reward: -1.0,
            failure: true,
            bumped: true,
            danger: true,
            distance_m: 0.0,
            ..StepOutcome::default()
        };
        m.record_step(&bump, Pose::new(0.5, 0.5, 0.0));
        let escape = RecoveryOutcome {
            moves: 4,
            escaped: true,
            escape_moves: 7,
            escape_failures: 1,
            escape_collisions: 0,
            ..RecoveryOutcome::default()
        };
        m.record_recovery(&escape, Pose::new(0.5, 0.5, 0.0));
        let reset = RecoveryOutcome { escape_reset: true, ..RecoveryOutcome::default() };
        m.record_recovery(&reset, Pose::new(1.5, 0.5, 0.0));
        let s = m.summary();
        assert_eq!((s.failures, s.collisions, s.danger_zone), (2, 1, 1), "the escape's danger-zone failure");
        assert_eq!((s.escapes, s.escape_resets, s.escape_failures, s.escape_moves), (1, 1, 1, 7));
        assert_eq!((s.external_resets, s.recovery_moves), (0, 4), "an escape reset is not an external one");
        assert!((s.failures_per_1000_steps - 2000.0).abs() < 1e-9, "per policy step");
    }
}
