//! `sonarq.MultiEnv`: K robots in one world that see and stop at one another
//! ([`sonarq::sim::MultiEnv`]), stepped together with the GIL released.

use numpy::{PyArray1, PyArray2};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sonarq::sim::{MultiEnv, RobotStep};

use crate::config::{Keywords, valid_config};
use crate::error::{BindError, BindResult};
use crate::vec_env::{batch, batch_actions, batch_mask, recoveries_dict};
use crate::world::world_arg;

/// K robots in one world, stepped robot 0 first (each against the others' new poses); a failed
/// robot recovers at the start of the next step.
#[pyclass(name = "MultiEnv", module = "sonarq._sonarq")]
#[derive(Clone)]
pub struct PyMultiEnv {
    inner: MultiEnv,
    /// The seed it was built with (the copies [`PyMultiEnv::robot`] gives carry it).
    seed: u64,
}

/// `MultiEnv.step`'s `(ranges (K, S), rewards (K,), failures (K,), info)`.
type MultiStepResult<'py> =
    (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<bool>>, Bound<'py, PyDict>);

/// One field of every robot's step as a `(K,)` array.
fn field<'py, T: numpy::Element>(
    py: Python<'py>,
    steps: &[RobotStep],
    f: fn(&RobotStep) -> T,
) -> Bound<'py, PyArray1<T>> {
    PyArray1::from_iter(py, steps.iter().map(f))
}

/// `MultiEnv.step`'s `info`: (K,) arrays of the outcomes' other fields.
fn step_info<'py>(py: Python<'py>, steps: &[RobotStep]) -> PyResult<Bound<'py, PyDict>> {
    let info = PyDict::new(py);
    info.set_item(intern!(py, "bumped"), field(py, steps, |s| s.outcome.bumped))?;
    info.set_item(intern!(py, "danger"), field(py, steps, |s| s.outcome.danger))?;
    info.set_item(intern!(py, "distance"), field(py, steps, |s| s.outcome.distance_m))?;
    info.set_item(intern!(py, "mover_collision"), field(py, steps, |s| s.outcome.mover_collision))?;
    info.set_item(intern!(py, "robot_collision"), field(py, steps, |s| s.robot_collision))?;
    Ok(info)
}

impl PyMultiEnv {
    /// Steps (or, for `None`, reset-steps) every robot with the GIL released; the readings and
    /// the outcomes as arrays.
    fn run<'py>(&mut self, py: Python<'py>, acts: &[Option<usize>]) -> BindResult<MultiStepResult<'py>> {
        let inner = &mut self.inner;
        py.detach(|| inner.step_or_reset(acts).map(|_| ()))?;
        let steps = self.inner.steps();
        let info = step_info(py, steps).map_err(BindError::Python)?;
        Ok((
            self.ranges(py)?,
            field(py, steps, |s| s.outcome.reward),
            field(py, steps, |s| s.outcome.failure),
            info,
        ))
    }

    /// The readings as a fresh `(K, sonars)` array.
    fn ranges<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyArray2<f64>>> {
        batch(py, self.inner.readings(), self.inner.len(), self.inner.num_sonars())
    }
}

#[pymethods]
impl PyMultiEnv {
    /// `MultiEnv(world, robots, *, config=None, **keywords)`, keywords as for `Env`; robot `i`
    /// draws from stream `i` of the seed (robot 0 as `Env(world, seed=...)` does).
    #[new]
    #[pyo3(signature = (world, robots, *, config = None, **keywords))]
    fn new(
        py: Python<'_>,
        world: &Bound<'_, PyAny>,
        robots: usize,
        config: Option<&Bound<'_, PyAny>>,
        keywords: Option<&Bound<'_, PyDict>>,
    ) -> BindResult<Self> {
        let world = world_arg(world)?;
        let config = valid_config(py, config, keywords, Keywords::Run)?;
        let world = world.world;
        let seed = config.seed;
        let inner = py.detach(|| MultiEnv::new(&world, &config.env, robots, seed))?;
        Ok(Self { inner, seed })
    }

    /// A copy with its own running state (the immutable world is shared).
    fn __copy__(&self) -> Self {
        self.clone()
    }

    /// As `__copy__`: nothing is shared but the immutable world.
    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.clone()
    }

    /// Every robot back (robot 0 to the world's start, the others to seeded random free poses
    /// clear of it and of one another); ranges of shape (K, sonars).
    fn reset<'py>(&mut self, py: Python<'py>) -> BindResult<Bound<'py, PyArray2<f64>>> {
        let inner = &mut self.inner;
        py.detach(|| inner.reset().map(|_| ()))?;
        self.ranges(py)
    }

    /// Steps every robot with `actions[i]` (GIL released): `(ranges (K, S), rewards (K,),
    /// failures (K,), info)`, `info` holding (K,) arrays `bumped`, `danger`, `distance`,
    /// `mover_collision` and `robot_collision`.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
    ) -> BindResult<MultiStepResult<'py>> {
        let acts = batch_actions(actions, self.inner.len(), self.inner.num_actions())?;
        self.run(py, &acts.into_iter().map(Some).collect::<Vec<_>>())
    }

    /// As `step`, but where `resets[i]` robot `i` takes a *reset step*: it recovers if it failed
    /// (see `last_recoveries`) and otherwise stands still, with reward 0 and nothing driven.
    fn step_or_reset<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
        resets: &Bound<'py, PyAny>,
    ) -> BindResult<MultiStepResult<'py>> {
        let n = self.inner.len();
        let acts = batch_actions(actions, n, self.inner.num_actions())?;
        let resets = batch_mask(resets, n, "resets")?;
        self.run(py, &acts.into_iter().zip(resets).map(|(a, r)| (!r).then_some(a)).collect::<Vec<_>>())
    }

    /// The recoveries run at the start of the last step: `recovered` (K,) bool, and the
    /// `Env.last_recovery` fields as (K,) arrays (zero where `recovered` is false).
    #[getter]
    fn last_recoveries<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        recoveries_dict(py, self.inner.recoveries())
    }

    /// The latest readings of every robot, shape (K, sonars).
    #[getter(ranges)]
    fn ranges_now<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyArray2<f64>>> {
        self.ranges(py)
    }

    /// Poses of every robot `[x, y, theta]`, shape (K, 3).
    #[getter]
    fn poses<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyArray2<f64>>> {
        let flat: Vec<f64> = self.inner.poses().iter().flat_map(|p| [p.x, p.y, p.theta]).collect();
        batch(py, &flat, self.inner.len(), 3)
    }

    /// Every mover's centre `[x, y]`, metres, shape (movers, 2).
    #[getter]
    fn mover_positions<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyArray2<f64>>> {
        let positions = self.inner.mover_positions();
        let flat: Vec<f64> = positions.iter().flatten().copied().collect();
        batch(py, &flat, positions.len(), 2)
    }

    /// A copy of robot `i` as a lone `Env` — its pose, readings, sonars and outline — e.g. to
    /// render it; stepping the copy moves it alone (the others stay where they were).
    fn robot(&self, i: usize) -> BindResult<crate::env::PyEnv> {
        let n = self.inner.len();
        let env = self
            .inner
            .robots()
            .get(i)
            .ok_or_else(|| BindError::Value(format!("`i` must be in 0..{n}, got {i}")))?;
        Ok(crate::env::PyEnv::from_parts(
            env.clone(),
            self.seed,
            crate::snapshot::Counters::default(),
            sonarq::sim::RecoveryOutcome::default(),
        ))
    }

    /// Whether robot `i` failed in the last step (it recovers at the start of the next).
    fn is_failed(&self, i: usize) -> BindResult<bool> {
        let n = self.inner.len();
        self.inner
            .robots()
            .get(i)
            .map(sonarq::sim::Env::is_failed)
            .ok_or_else(|| BindError::Value(format!("`i` must be in 0..{n}, got {i}")))
    }

    /// Number of robots.
    fn __len__(&self) -> usize {
        self.inner.len()
    }

    /// Number of actions.
    #[getter]
    fn n_actions(&self) -> usize {
        self.inner.num_actions()
    }

    /// Number of sonars of each robot.
    #[getter]
    fn n_sonars(&self) -> usize {
        self.inner.num_sonars()
    }

    /// Sonar maximum range, metres.
    #[getter]
    fn max_range(&self) -> f64 {
        self.inner.robots().first().map_or(0.0, |e| e.sonar().max_range_m())
    }
}
