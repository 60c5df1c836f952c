//! `sonarq.GoalTask`: the goal task of `train --task goal` (goals, reach, time-out, sensing,
//! SPL), fed from an `Env` — the rules `sonarq/Goal-v0` steps by.

use pyo3::prelude::*;
use pyo3::types::PyDict;
use sonarq::goal::goal_rng;
use sonarq::sim::goal::{FinishedGoal, GoalConfig, GoalTask};
use sonarq::sim::{Env, Pose};

use crate::config::table_config;
use crate::env::{PyEnv, seed_arg};
use crate::error::{BindError, BindResult};

/// The goal task of one robot: one goal at a time, given from the world's points or drawn.
#[pyclass(name = "GoalTask", module = "sonarq._sonarq")]
pub struct PyGoalTask {
    inner: GoalTask,
}

/// `[goal.task]` keys from keywords, through the one config schema (errors name
/// `goal.task.<key>`).
fn goal_config(keywords: Option<&Bound<'_, PyDict>>) -> BindResult<GoalConfig> {
    Ok(table_config("goal.task", keywords)?.goal.task)
}

/// A finished goal as a dict: `end` (`"reached"`, `"timed_out"`, `"abandoned"`), `position`,
/// `steps`, `driven_m`, `shortest_m`, `failures`, `spl`.
fn finished(py: Python<'_>, goal: Option<FinishedGoal>) -> BindResult<Option<Bound<'_, PyAny>>> {
    let Some(goal) = goal else { return Ok(None) };
    let d = pythonize::pythonize(py, &goal).map_err(|e| BindError::State(e.to_string()))?;
    d.set_item("spl", goal.spl()).map_err(|e| BindError::State(e.to_string()))?;
    Ok(Some(d))
}

/// The pose of `env`'s robot.
fn pose_of(env: &Bound<'_, PyEnv>) -> Pose {
    env.borrow().inner.pose()
}

/// The simulator inside `env`.
fn with_env<T>(env: &Bound<'_, PyEnv>, f: impl FnOnce(&Env) -> T) -> T {
    f(&env.borrow().inner)
}

#[pymethods]
impl PyGoalTask {
    /// `GoalTask(env, *, seed=0, **keys)`: the task in `env`'s world, its first goal given from
    /// the robot's pose; `seed` fixes the draws and sensing noise (the stream `train` uses for
    /// the first world); keywords are the `[goal.task]` keys (`goal_radius_m=0.3`,
    /// `steps_per_goal=600`, `min_distance_m`, `source`, `clearance_m`, `path_cell_m`,
    /// `distance_noise_m`, `bearing_noise_deg`, `guidance="direct"|"planned"`, `lookahead_m`,
    /// `inflation_m`).
    #[new]
    #[pyo3(signature = (env, *, seed = None, **keywords))]
    fn new(
        env: &Bound<'_, PyEnv>,
        seed: Option<&Bound<'_, PyAny>>,
        keywords: Option<&Bound<'_, PyDict>>,
    ) -> BindResult<Self> {
        let seed = seed.map(seed_arg).transpose()?.unwrap_or(0);
        let config = goal_config(keywords)?;
        let inner = with_env(env, |e| GoalTask::new(e.world(), config, goal_rng(seed, 0), e.pose()))?;
        Ok(Self { inner })
    }

    /// After one `env.step` that drove `distance` metres (`failure`: it failed): the goal that
    /// ended (reached within the radius, or timed out on its last step) as a dict, else `None`.
    /// The next goal is given at once.
    #[pyo3(signature = (env, distance, failure))]
    fn after_step<'py>(
        &mut self,
        py: Python<'py>,
        env: &Bound<'py, PyEnv>,
        distance: f64,
        failure: bool,
    ) -> BindResult<Option<Bound<'py, PyAny>>> {
        finished(py, self.inner.after_step(pose_of(env), distance, failure)?)
    }

    /// After `env.recover()` moved the robot from `start = (x, y, theta)`: its net displacement
    /// counts as driven; the goal if the recovery reached it, else `None`.
    fn after_recovery<'py>(
        &mut self,
        py: Python<'py>,
        start: (f64, f64, f64),
        env: &Bound<'py, PyEnv>,
    ) -> BindResult<Option<Bound<'py, PyAny>>> {
        let from = Pose::new(start.0, start.1, start.2);
        finished(py, self.inner.after_recovery(from, pose_of(env))?)
    }

    /// The robot was put somewhere else (a reset): the goal is abandoned (returned, unless no
    /// step was spent on it) and the next one given from the new pose.
    fn placed<'py>(
        &mut self,
        py: Python<'py>,
        env: &Bound<'py, PyEnv>,
    ) -> BindResult<Option<Bound<'py, PyAny>>> {
        finished(py, self.inner.placed(pose_of(env))?)
    }

    /// `(distance_m, bearing_rad)` of the goal in the robot's frame (bearing in (−π, π],
    /// positive to the left), with the configured noise.
    fn sense(&mut self, env: &Bound<'_, PyEnv>) -> (f64, f64) {
        let reading = self.inner.sense(pose_of(env));
        (reading.distance_m, reading.bearing_rad)
    }

    /// The shortest-path distance (metres, A* grid with the robot's clearance) from the robot to
    /// the goal, or `None` where no clear cell leads there.
    fn path_distance(&mut self, env: &Bound<'_, PyEnv>) -> Option<f64> {
        self.inner.path_distance_m(pose_of(env))
    }

    /// The current goal's position `(x, y)`, metres.
    #[getter]
    fn goal(&self) -> (f64, f64) {
        let [x, y] = self.inner.goal();
        (x, y)
    }

    /// The reach radius, metres.
    #[getter]
    fn goal_radius(&self) -> f64 {
        self.inner.config().goal_radius_m
    }

    /// The step budget of one goal.
    #[getter]
    fn steps_per_goal(&self) -> usize {
        self.inner.config().steps_per_goal
    }

    /// Policy steps spent on the current goal.
    #[getter]
    fn goal_steps(&self) -> usize {
        self.inner.goal_steps()
    }

    /// The totals over finished goals, as `summary.json`'s `goal` block.
    fn summary<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyAny>> {
        pythonize::pythonize(py, &self.inner.stats().summary()).map_err(|e| BindError::State(e.to_string()))
    }
}
