//! [`GoalTask`]: the goals of one robot in one world, one at a time — given from the world's
//! named points in order or drawn, judged reached or timed out, sensed in the robot's frame.

use std::sync::Arc;

use rand_chacha::ChaCha8Rng;

use super::config::{GoalConfig, GoalSource, Guidance};
use super::draw::draw_goal;
use super::path::PathGrid;
use super::sense::GoalReading;
use super::stats::{FinishedGoal, GoalEnd, GoalStats};
use crate::error::{Result, SimError};
use crate::pose::Pose;
use crate::world::World;

/// The goal being pursued.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Active {
    position: [f64; 2],
    shortest_m: f64,
    steps: usize,
    driven_m: f64,
    failures: usize,
}

/// The goal task of one robot in one world.
///
/// Call [`GoalTask::after_step`] after every policy step, [`GoalTask::after_recovery`] after
/// every recovery and [`GoalTask::placed`] whenever the robot is put somewhere else; each
/// returns the goal that ended, if one did, and the next goal is then given at once.
///
/// # Example
/// ```
/// use sonarq_sim::goal::{GoalConfig, GoalEnd, GoalTask};
/// use sonarq_sim::{ChaCha8Rng, Obstacle, Pose, World};
/// use rand::SeedableRng;
/// let room = World::new(
///     "room",
///     vec![Obstacle::Wall { points: vec![[0.0, 0.0], [8.0, 0.0], [8.0, 4.0], [0.0, 4.0]], closed: true }],
///     Some(Pose::new(1.0, 2.0, 0.0)),
/// )?;
/// let start = Pose::new(1.0, 2.0, 0.0);
/// let mut task = GoalTask::new(&room, GoalConfig::default(), ChaCha8Rng::seed_from_u64(0), start)?;
/// let goal = task.goal();
/// // Teleport next to the goal: the next step reaches it.
/// let near = Pose::new(goal[0] + 0.1, goal[1], 0.0);
/// let ended = task.after_step(near, 0.1, false)?.expect("reached");
/// assert_eq!(ended.end, GoalEnd::Reached);
/// assert_eq!(task.stats().reached, 1);
/// # Ok::<(), sonarq_sim::SimError>(())
/// ```
#[derive(Debug, Clone)]
pub struct GoalTask {
    config: GoalConfig,
    grid: Arc<PathGrid>,
    world: String,
    points: Vec<[f64; 2]>,
    next_point: usize,
    rng: ChaCha8Rng,
    active: Active,
    /// The path distance field of the active goal, computed on first use.
    field: Option<Vec<f64>>,
    /// The inflated cost field planned guidance descends, computed on first use (unused
    /// without inflation: then it descends `field`).
    guide: Option<Vec<f64>>,
    stats: GoalStats,
}

impl GoalTask {
    /// The task on `world` (validating `config`), its draws and sensing noise from `rng`, the
    /// first goal given from `pose`.
    ///
    /// Goals from points ([`GoalSource`]) must each lie on a clear cell of the path grid, else
    /// the error names the point.
    pub fn new(world: &World, config: GoalConfig, rng: ChaCha8Rng, pose: Pose) -> Result<Self> {
        config.validate()?;
        let grid = Arc::new(PathGrid::new(world, config.path_cell_m, config.clearance_m));
        Self::on_grid(world, config, grid, rng, pose)
    }

    /// [`GoalTask::new`] on a path grid already built for `world` with `config`'s `path_cell_m`
    /// and `clearance_m` (several robots in one world share it).
    pub fn on_grid(
        world: &World,
        config: GoalConfig,
        grid: Arc<PathGrid>,
        rng: ChaCha8Rng,
        pose: Pose,
    ) -> Result<Self> {
        config.validate()?;
        let use_points = match config.source {
            GoalSource::Auto => !world.points().is_empty(),
            GoalSource::Points if world.points().is_empty() => {
                return Err(SimError::config(
                    "source",
                    "\"points\"",
                    format!("world {:?} has no named points", world.name()),
                ));
            }
            GoalSource::Points => true,
            GoalSource::Drawn => false,
        };
        let mut points = Vec::new();
        if use_points {
            for p in world.points() {
                let (x, y) = (p.pose.x, p.pose.y);
                if grid.nearest_clear(x, y).is_none() {
                    return Err(SimError::config(
                        "source",
                        "\"points\"",
                        format!(
                            "goal point {:?} at ({x}, {y}) of world {:?} is within clearance_m = {} of an obstacle or outside its free space",
                            p.name,
                            world.name(),
                            config.clearance_m
                        ),
                    ));
                }
                points.push([x, y]);
            }
        }
        let placeholder =
            Active { position: [pose.x, pose.y], shortest_m: 0.0, steps: 0, driven_m: 0.0, failures: 0 };
        let mut task = Self {
            config,
            grid,
            world: world.name().to_owned(),
            points,
            next_point: 0,
            rng,
            active: placeholder,
            field: None,
            guide: None,
            stats: GoalStats::default(),
        };
        task.give(pose)?;
        Ok(task)
    }

    /// Gives the next goal from `pose`: the next named point, or a draw.
    fn give(&mut self, pose: Pose) -> Result<()> {
        let from = [pose.x, pose.y];
        let position = if let Some(&p) = self.points.get(self.next_point % self.points.len().max(1)) {
            self.next_point = (self.next_point + 1) % self.points.len();
            p
        } else {
            draw_goal(&self.grid, from, self.config.min_distance_m, &mut self.rng).ok_or_else(|| {
                SimError::NoGoal {
                    world: self.world.clone(),
                    x: pose.x,
                    y: pose.y,
                    reason: format!(
                        "no cell with clearance_m = {} reachable from there lies min_distance_m = {} away",
                        self.config.clearance_m, self.config.min_distance_m
                    ),
                }
            })?
        };
        let shortest_m = self.grid.shortest_m(from, position).ok_or_else(|| SimError::NoGoal {
            world: self.world.clone(),
            x: pose.x,
            y: pose.y,
            reason: format!("goal ({}, {}) cannot be reached from there", position[0], position[1]),
        })?;
        self.active = Active { position, shortest_m, steps: 0, driven_m: 0.0, failures: 0 };
        self.field = None;
        self.guide = None;
        Ok(())
    }

    /// Ends the current goal with `end` and gives the next from `pose`.
    fn finish(&mut self, end: GoalEnd, pose: Pose) -> Result<FinishedGoal> {
        let a = self.active;
        let done = FinishedGoal {
            end,
            position: a.position,
            steps: a.steps,
            driven_m: a.driven_m,
            shortest_m: a.shortest_m,
            failures: a.failures,
        };
        self.stats.add(&done);
        self.give(pose)?;
        Ok(done)
    }

    fn within_radius(&self, pose: Pose) -> bool {
        let [gx, gy] = self.active.position;
        (gx - pose.x).hypot(gy - pose.y) <= self.config.goal_radius_m
    }

    /// After one policy step that drove `distance_m` and ended at `pose` (`failure`: it failed):
    /// the goal is reached when `pose` is within `goal_radius_m` of it, timed out when this was
    /// its `steps_per_goal`-th step; the goal that ended, if any.
    pub fn after_step(&mut self, pose: Pose, distance_m: f64, failure: bool) -> Result<Option<FinishedGoal>> {
        self.active.steps += 1;
        self.active.driven_m += distance_m;
        self.active.failures += usize::from(failure);
        if self.within_radius(pose) {
            return self.finish(GoalEnd::Reached, pose).map(Some);
        }
        if self.active.steps >= self.config.steps_per_goal {
            return self.finish(GoalEnd::TimedOut, pose).map(Some);
        }
        Ok(None)
    }

    /// After a recovery that moved the robot from `from` to `to`: its net displacement counts as
    /// driven, and the goal is reached if `to` is within the radius.
    pub fn after_recovery(&mut self, from: Pose, to: Pose) -> Result<Option<FinishedGoal>> {
        self.active.driven_m += (to.x - from.x).hypot(to.y - from.y);
        if self.within_radius(to) {
            return self.finish(GoalEnd::Reached, to).map(Some);
        }
        Ok(None)
    }

    /// The robot was put at `pose` (not driven there): the goal is abandoned and the next one
    /// given from `pose`. A goal no policy step was spent on is not counted (`None`): it is
    /// given anew.
    pub fn placed(&mut self, pose: Pose) -> Result<Option<FinishedGoal>> {
        if self.active.steps == 0 {
            self.give(pose)?;
            return Ok(None);
        }
        self.finish(GoalEnd::Abandoned, pose).map(Some)
    }

    /// The goal as the robot at `pose` senses it (with the configured noise, drawn from the
    /// task's own stream): the goal itself, or with [`Guidance::Planned`] the path distance and
    /// the bearing of the planner's carrot (the goal itself where no path leads from `pose`).
    pub fn sense(&mut self, pose: Pose) -> GoalReading {
        let sd = (self.config.distance_noise_m, self.config.bearing_noise_deg.to_radians());
        let goal = self.active.position;
        let exact = match self.config.guidance {
            Guidance::Direct => GoalReading::exact(pose, goal),
            Guidance::Planned => self.planned(pose).unwrap_or_else(|| GoalReading::exact(pose, goal)),
        };
        exact.with_noise(sd, &mut self.rng)
    }

    /// The planner's exact guidance from `pose`: path distance and the carrot's bearing.
    fn planned(&mut self, pose: Pose) -> Option<GoalReading> {
        let distance_m = self.path_distance_m(pose)?;
        let goal = self.active.position;
        // Without inflation the guidance descends the distance field `path_distance_m` made.
        if self.config.inflation_m > 0.0 && self.guide.is_none() {
            self.guide = self.grid.inflated_field(goal, self.config.inflation_m);
        }
        let guide = if self.config.inflation_m > 0.0 { self.guide.as_ref() } else { self.field.as_ref() }?;
        let carrot = self.grid.carrot(guide, [pose.x, pose.y], goal, self.config.lookahead_m)?;
        Some(GoalReading { distance_m, bearing_rad: GoalReading::exact(pose, carrot).bearing_rad })
    }

    /// The path distance (metres) from `pose` to the current goal over the clearance grid: the
    /// grid distance of the clear cell nearest `pose` plus the straight piece to its centre (the
    /// potential of progress shaping). `None` where no clear cell near `pose` leads to the goal.
    pub fn path_distance_m(&mut self, pose: Pose) -> Option<f64> {
        if self.field.is_none() {
            self.field = self.grid.distance_field(self.active.position);
        }
        let field = self.field.as_ref()?;
        let c = self.grid.nearest_clear(pose.x, pose.y)?;
        let (cx, cy) = self.grid.center(c);
        let d = field.get(c).copied()? + (cx - pose.x).hypot(cy - pose.y);
        d.is_finite().then_some(d)
    }

    /// The current goal's position, metres.
    pub fn goal(&self) -> [f64; 2] {
        self.active.position
    }

    /// The current goal's shortest path length from where it was given, metres.
    pub fn goal_shortest_m(&self) -> f64 {
        self.active.shortest_m
    }

    /// Policy steps spent on the current goal.
    pub fn goal_steps(&self) -> usize {
        self.active.steps
    }

    /// The totals over finished goals.
    pub fn stats(&self) -> &GoalStats {
        &self.stats
    }

    /// The configuration.
    pub fn config(&self) -> &GoalConfig {
        &self.config
    }

    /// The path grid the shortest paths are searched on.
    pub fn grid(&self) -> &Arc<PathGrid> {
        &self.grid
    }
}
