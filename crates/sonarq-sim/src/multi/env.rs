//! [`MultiEnv`]: K robots in one world, each an [`Env`] whose dynamic-obstacle layer holds the
//! world's movers (moved here, once per step) and the other robots' footprints.

use std::sync::Arc;

use super::parts::{most_robots, ran_into_robot, robot_part};
use crate::dynamic::Dynamic;
use crate::env::{Env, EnvConfig, StepOutcome};
use crate::error::{Result, SimError, check_count};
use crate::motion::MIN_CLEARANCE_M;
use crate::movers::{Movers, Obstruction};
use crate::narrow::Part;
use crate::pose::Pose;
use crate::recovery::RecoveryOutcome;
use crate::vec_env::env_rng;
use crate::world::World;

/// Most robots one [`MultiEnv`] may hold.
pub const MAX_ROBOTS: usize = 64;

/// One robot's share of a [`MultiEnv::step`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RobotStep {
    /// The step as the robot's own [`Env`] judged it (a mover that ran into it included).
    pub outcome: StepOutcome,
    /// The robot ran into another robot (a failure, with `outcome.bumped` set; counted apart as
    /// `robot_collisions`). The robot it ran into is not failed by it.
    pub robot_collision: bool,
}

/// K robots in one world, stepped together in a fixed order (see [`crate::multi`] for the
/// rules).
///
/// # Example
/// ```
/// use std::sync::Arc;
/// use sonarq_sim::{EnvConfig, MultiEnv, Obstacle, Pose, World};
/// let world = Arc::new(World::new(
///     "room",
///     vec![Obstacle::Wall {
///         points: vec![[0.0, 0.0], [8.0, 0.0], [8.0, 6.0], [0.0, 6.0]],
///         closed: true,
///     }],
///     Some(Pose::new(1.5, 3.0, 0.0)),
/// )?);
/// let mut robots = MultiEnv::new(&world, &EnvConfig::default(), 3, 7)?;
/// assert_eq!(robots.readings().len(), 3 * 8);
/// let steps = robots.step(&[0, 1, 2])?;
/// assert_eq!(steps.len(), 3);
/// # Ok::<(), sonarq_sim::SimError>(())
/// ```
#[derive(Debug, Clone)]
pub struct MultiEnv {
    world: Arc<World>,
    robots: Vec<Env>,
    /// The world's movers, moved once per step for every robot.
    movers: Movers,
    /// The other robots' parts, for judging whether a bump was a robot collision.
    others: Dynamic,
    steps: Vec<RobotStep>,
    recoveries: Vec<Option<RecoveryOutcome>>,
    stopped: Vec<usize>,
    readings: Vec<f64>,
}

impl MultiEnv {
    /// `count` robots (1 to [`MAX_ROBOTS`], and no more footprints than the free space holds)
    /// on `world`, robot `i` seeded with [`env_rng`]`(seed, i)`: robot 0 at the world's start
    /// (or a seeded random free pose without one), every other at a seeded random free pose
    /// clear of the robots placed before it.
    pub fn new(world: &Arc<World>, config: &EnvConfig, count: usize, seed: u64) -> Result<Self> {
        Self::with_streams(world, config, count, (seed, 0))
    }

    /// [`MultiEnv::new`] with robot `i` seeded with [`env_rng`]`(seed, first_stream + i)` (a
    /// training run keeps stream 0 for its learner).
    pub fn with_streams(
        world: &Arc<World>,
        config: &EnvConfig,
        count: usize,
        (seed, first_stream): (u64, usize),
    ) -> Result<Self> {
        check_count("robots", count, 1, MAX_ROBOTS)?;
        let stream = |i: usize| env_rng(seed, first_stream.saturating_add(i));
        let first = Env::with_rng(Arc::clone(world), config.clone(), stream(0))?;
        let most = most_robots(world, first.robot());
        if count > most {
            return Err(SimError::config(
                "robots",
                count,
                format!("the free space of world {:?} holds at most {most} robot footprints", world.name()),
            ));
        }
        let mut multi = Self {
            movers: Movers::new(world.movers(), &stream(0)),
            world: Arc::clone(world),
            robots: Vec::with_capacity(count),
            others: Dynamic::default(),
            steps: vec![RobotStep::default(); count],
            recoveries: vec![None; count],
            stopped: vec![0; count],
            readings: Vec::with_capacity(count * first.num_sonars()),
        };
        multi.robots.push(first);
        multi.robots[0].hand_over_layer();
        multi.show_others(0, 0);
        for i in 1..count {
            let mut env = Env::with_rng(Arc::clone(world), config.clone(), stream(i))?;
            env.hand_over_layer();
            multi.robots.push(env);
            multi.place_random(i)?;
        }
        multi.sense_all_but_last();
        Ok(multi)
    }

    /// Every robot back: the movers at their starts, robot 0 as [`Env::reset`] puts it, then
    /// each other at a seeded random free pose clear of those placed before it. Returns the
    /// readings (`len() × num_sonars()`, row-major).
    pub fn reset(&mut self) -> Result<&[f64]> {
        self.movers.reset(self.world.movers());
        self.show_others(0, 0);
        self.robots[0].reset_robot()?;
        for i in 1..self.robots.len() {
            self.place_random(i)?;
        }
        self.sense_all_but_last();
        Ok(&self.readings)
    }

    /// One step of every robot: `actions[i]` for robot `i`. First every robot that failed
    /// recovers (robot 0 first; [`MultiEnv::recoveries`]), then the movers move once, then the
    /// robots act in index order, each against the others where they are by then; then every
    /// robot but the last senses again, so all readings see the step's end.
    pub fn step(&mut self, actions: &[usize]) -> Result<&[RobotStep]> {
        let actions: Vec<Option<usize>> = actions.iter().copied().map(Some).collect();
        self.step_or_reset(&actions)
    }

    /// [`MultiEnv::step`] where robot `i` acts with `actions[i]`, or, for `None`, takes a *reset
    /// step*: it recovers if it failed (as every failed robot does first) and otherwise stands
    /// still, with a default (zero) [`RobotStep`] — Gymnasium's next-step autoreset.
    pub fn step_or_reset(&mut self, actions: &[Option<usize>]) -> Result<&[RobotStep]> {
        let count = self.robots.len();
        if actions.len() != count {
            return Err(SimError::BatchSize { what: "actions", expected: count, got: actions.len() });
        }
        let num_actions = self.num_actions();
        if let Some(&action) = actions.iter().flatten().find(|&&a| a >= num_actions) {
            return Err(SimError::InvalidAction { action, count: num_actions });
        }
        for i in 0..count {
            self.recoveries[i] = if self.robots[i].is_failed() {
                self.show_others(i, count);
                Some(self.robots[i].recover()?)
            } else {
                None
            };
        }
        self.advance_movers();
        for (i, action) in actions.iter().enumerate() {
            let Some(action) = *action else {
                self.steps[i] = RobotStep::default();
                continue;
            };
            self.show_others(i, count);
            let robot = &mut self.robots[i];
            let a = robot.checked_action(action)?;
            let outcome = robot.step_after_movers(a, self.stopped[i] > 0);
            let robot_collision = outcome.bumped
                && count > 1
                && ran_into_robot(
                    (&self.world, self.movers.layer()),
                    (robot.robot(), robot.pose()),
                    &self.others,
                );
            self.steps[i] = RobotStep { outcome, robot_collision };
        }
        self.sense_all_but_last();
        Ok(&self.steps)
    }

    /// Recovers robot `i` now, as [`Env::recover`] does, among the others where they stand (a
    /// training loop recovers each failed robot after its failure update; [`MultiEnv::step`]
    /// recovers any robot still failed). The others' readings are left as they are: they see
    /// where it went at the end of the next step. Returns the recovery.
    pub fn recover(&mut self, i: usize) -> Result<RecoveryOutcome> {
        self.check_index(i)?;
        self.show_others(i, self.robots.len());
        let recovery = self.robots[i].recover()?;
        let n = self.num_sonars();
        self.readings[i * n..(i + 1) * n].copy_from_slice(self.robots[i].readings());
        Ok(recovery)
    }

    /// An error unless robot `i` exists.
    fn check_index(&self, i: usize) -> Result<()> {
        let count = self.robots.len();
        if i < count {
            return Ok(());
        }
        Err(SimError::config("robot", i, format!("this MultiEnv has robots 0 to {}", count - 1)))
    }

    /// Moves the movers one `step_s`, stopping short of every robot; `stopped[i]` counts the
    /// movers robot `i` stopped.
    fn advance_movers(&mut self) {
        self.stopped.fill(0);
        if self.movers.is_empty() {
            return;
        }
        let robots: Vec<Obstruction> =
            self.robots.iter().map(|r| Obstruction::new(r.robot(), r.pose())).collect();
        let scene = self.world.scene();
        let walls = |core: &[[f64; 2]], r: f64| scene.clearance_within(core, r, 2.0 * MIN_CLEARANCE_M);
        let step_s = self.robots[0].config().step_s;
        self.movers.advance(self.world.movers(), &robots, step_s, walls, &mut self.stopped);
    }

    /// Puts robot `i`'s surroundings into its layer: the movers and robots `0..upto` but `i`
    /// where they are now (and the other robots alone into `self.others`).
    fn show_others(&mut self, i: usize, upto: usize) {
        let parts: Vec<Part> = (0..upto)
            .filter(|&j| j != i)
            .map(|j| robot_part(self.robots[j].robot(), self.robots[j].pose()))
            .collect();
        self.others.set(parts.iter().cloned());
        let movers = self.movers.parts(self.world.movers());
        self.robots[i].set_others(movers.chain(parts));
    }

    /// Places robot `i` at a seeded random free pose clear of robots `0..i`.
    fn place_random(&mut self, i: usize) -> Result<()> {
        self.show_others(i, i);
        let count = self.robots.len();
        self.robots[i].reset_random().map(|_| ()).map_err(|e| match e {
            SimError::NoFreePose { world, tries, .. } => SimError::config(
                "robots",
                count,
                format!("robot {i} found no free pose in world {world:?} clear of the robots before it ({tries} tries)"),
            ),
            other => other,
        })
    }

    /// Every robot but the last senses again among all the others (the last sensed after every
    /// move), and the readings buffer is refilled.
    fn sense_all_but_last(&mut self) {
        self.sense_all_but(self.robots.len().saturating_sub(1));
    }

    /// Every robot but `skip` senses again among all the others; the readings buffer is
    /// refilled.
    fn sense_all_but(&mut self, skip: usize) {
        let count = self.robots.len();
        for i in (0..count).filter(|&i| i != skip) {
            self.show_others(i, count);
            self.robots[i].sense();
        }
        self.readings.clear();
        for r in &self.robots {
            self.readings.extend_from_slice(r.readings());
        }
    }

    /// Moves robot `i` to `pose` as [`Env::set_pose`] does, which must also leave its footprint
    /// clear of every other robot; then every robot senses again. Returns all the readings.
    pub fn set_pose(&mut self, i: usize, pose: Pose) -> Result<&[f64]> {
        self.check_index(i)?;
        self.show_others(i, self.robots.len());
        self.robots[i].set_pose(pose)?;
        self.sense_all_but(i);
        Ok(&self.readings)
    }

    /// The readings of every robot, metres, row-major (`len() × num_sonars()`).
    pub fn readings(&self) -> &[f64] {
        &self.readings
    }

    /// What the last [`MultiEnv::step`] did for each robot.
    pub fn steps(&self) -> &[RobotStep] {
        &self.steps
    }

    /// The recovery each robot ran at the start of the last step (`None`: it had not failed).
    pub fn recoveries(&self) -> &[Option<RecoveryOutcome>] {
        &self.recoveries
    }

    /// The robots, in step order: each one's pose, readings, rays and failure state.
    pub fn robots(&self) -> &[Env] {
        &self.robots
    }

    /// Every robot's pose, in step order.
    pub fn poses(&self) -> Vec<Pose> {
        self.robots.iter().map(Env::pose).collect()
    }

    /// Number of robots.
    pub fn len(&self) -> usize {
        self.robots.len()
    }

    /// Always false: a `MultiEnv` holds at least one robot.
    pub fn is_empty(&self) -> bool {
        self.robots.is_empty()
    }

    /// Number of sonars of each robot.
    pub fn num_sonars(&self) -> usize {
        self.robots[0].num_sonars()
    }

    /// Number of actions of each robot.
    pub fn num_actions(&self) -> usize {
        self.robots[0].num_actions()
    }

    /// The world.
    pub fn world(&self) -> &Arc<World> {
        &self.world
    }

    /// Every mover's centre `[x, y]` in metres, in the order of [`World::movers`].
    pub fn mover_positions(&self) -> Vec<[f64; 2]> {
        self.movers.positions().collect()
    }
}
