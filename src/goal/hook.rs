//! [`GoalHook`]: the goal task inside the run loop — one [`GoalTask`] per world, the goal's
//! inputs, which behaviour acts, and the reward terms of the goal.

use sonarq_learn::PolarCoder;
use sonarq_record::GoalMarker;
use sonarq_sim::goal::{FinishedGoal, GoalEnd, GoalStats, GoalSummary, GoalTask};
use sonarq_sim::{ChaCha8Rng, Env, Pose, StepOutcome, env_rng};

use super::arbiter::{front_sonars, must_avoid, toward};
use crate::config::{Coordination, GoalRunConfig, RunConfig, TaskKind};
use crate::error::Result;

/// First RNG stream of the goal tasks: far above the simulator's `1 + world index` streams, so
/// that the goals never share numbers with the wander run's draws.
pub const GOAL_STREAM: usize = 1 << 32;

/// The goal task's RNG for world `index` of a run with `seed`.
pub fn goal_rng(seed: u64, index: usize) -> ChaCha8Rng {
    env_rng(seed, GOAL_STREAM.saturating_add(index))
}

/// What a step meant for the goal.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GoalStep {
    /// Reward the learner gets for the goal (reach and shaping; 0 when arbitrated).
    pub reward: f64,
    /// The goal that ended with this step, if one did.
    pub ended: Option<FinishedGoal>,
    /// The goal was reached and that ends the learner's trial with a terminal update (coded).
    pub terminal: bool,
}

/// The goal task of a run over one or more worlds.
#[derive(Debug)]
pub struct GoalHook {
    config: GoalRunConfig,
    gamma: f64,
    tasks: Vec<GoalTask>,
    front: Vec<usize>,
    /// The potential Φ of the latest state (`None` after a jump or a new goal).
    potential: Option<f64>,
}

impl GoalHook {
    /// The goal hook of a run (`None` for `task = "wander"`), one task per environment, each
    /// starting from its robot's pose.
    pub fn open(config: &RunConfig, envs: &[Env]) -> Result<Option<Self>> {
        if config.task != TaskKind::Goal {
            return Ok(None);
        }
        let tasks = envs
            .iter()
            .enumerate()
            .map(|(i, env)| {
                GoalTask::new(env.world(), config.goal.task, goal_rng(config.seed, i), env.pose())
            })
            .collect::<std::result::Result<Vec<_>, _>>()?;
        let front =
            envs.first().map(|e| front_sonars(e.robot().sonars(), config.goal.front_deg)).unwrap_or_default();
        Ok(Some(Self { config: config.goal, gamma: config.agent.gamma, tasks, front, potential: None }))
    }

    /// The goal's coder, when its code is part of the learner's input.
    fn coder(&self) -> Option<&PolarCoder> {
        (self.config.coordination == Coordination::Coded).then_some(&self.config.coding)
    }

    /// Writes the goal's inputs for the robot of `env` in world `current` into `out` (the
    /// learner's input after the ranges; empty when arbitrated).
    pub fn code_into(&mut self, current: usize, env: &Env, out: &mut [f64]) -> Result<()> {
        let Some(coder) = self.coder().copied() else {
            return Ok(());
        };
        let Some(task) = self.tasks.get_mut(current) else {
            return Ok(());
        };
        let r = task.sense(env.pose());
        coder.code_into(r.distance_m, r.bearing_rad, out)?;
        Ok(())
    }

    /// The goal-seeking rule's action when it, not the learner, acts now (arbitrated, no front
    /// reading under `avoid_below_m`); `None` when the learner acts.
    pub fn rule_action(&mut self, current: usize, env: &Env) -> Option<usize> {
        if self.config.coordination != Coordination::Arbitrated
            || must_avoid(env.readings(), &self.front, self.config.avoid_below_m)
        {
            return None;
        }
        let r = self.tasks.get_mut(current)?.sense(env.pose());
        toward(&env.config().actions, r.bearing_rad)
    }

    /// After a policy step of `env` in world `current`: the goal's reward (reach, shaping) and
    /// the goal that ended, if any.
    pub fn after_step(&mut self, current: usize, env: &Env, outcome: &StepOutcome) -> Result<GoalStep> {
        let Some(task) = self.tasks.get_mut(current) else {
            return Ok(GoalStep::default());
        };
        let ended = task.after_step(env.pose(), outcome.distance_m, outcome.failure)?;
        if self.config.coordination == Coordination::Arbitrated {
            return Ok(GoalStep { reward: 0.0, ended, terminal: false });
        }
        let w = self.config.progress_weight;
        let reward = match ended {
            Some(g) if g.end == GoalEnd::Reached => {
                // Terminal: Φ of the goal is 0.
                let shaping = self.potential.map_or(0.0, |phi| -phi);
                self.potential = None;
                self.config.reach_reward + shaping
            }
            Some(_) => {
                self.potential = None;
                0.0
            }
            None if w > 0.0 => {
                let phi = task.path_distance_m(env.pose()).map(|d| -w * d);
                let shaping = match (self.potential, phi) {
                    (Some(before), Some(after)) => self.gamma * after - before,
                    _ => 0.0,
                };
                self.potential = phi;
                shaping
            }
            None => 0.0,
        };
        let terminal = ended.is_some_and(|g| g.end == GoalEnd::Reached);
        Ok(GoalStep { reward, ended, terminal })
    }

    /// After a recovery of `env` in world `current` that started at `from`.
    pub fn after_recovery(&mut self, current: usize, from: Pose, env: &Env) -> Result<Option<FinishedGoal>> {
        self.potential = None;
        match self.tasks.get_mut(current) {
            Some(task) => Ok(task.after_recovery(from, env.pose())?),
            None => Ok(None),
        }
    }

    /// The robot of world `current` was put elsewhere: its goal is abandoned.
    pub fn placed(&mut self, current: usize, env: &Env) -> Result<Option<FinishedGoal>> {
        self.potential = None;
        match self.tasks.get_mut(current) {
            Some(task) => Ok(task.placed(env.pose())?),
            None => Ok(None),
        }
    }

    /// The current goal of world `current`, metres.
    pub fn goal(&self, current: usize) -> Option<[f64; 2]> {
        self.tasks.get(current).map(GoalTask::goal)
    }

    /// The current goal of world `current` as `/goal` logs it (position and reach radius).
    pub fn marker(&self, current: usize) -> Option<GoalMarker> {
        self.goal(current)
            .map(|position_m| GoalMarker { position_m, radius_m: self.config.task.goal_radius_m })
    }

    /// The figures over every world.
    pub fn summary(&self) -> GoalSummary {
        let mut all = GoalStats::default();
        for t in &self.tasks {
            all.merge(t.stats());
        }
        all.summary()
    }
}
