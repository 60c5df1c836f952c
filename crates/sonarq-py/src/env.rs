//! `sonarq.Env` and `sonarq.VecEnv`: the simulator from Python.

use std::sync::Arc;

use numpy::ndarray::ArrayView2;
use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyUntypedArrayMethods, ToPyArray};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sonarq::sim::{Env, Pose, RecoveryOutcome, SimError, VecEnv};

use crate::arrays::float_array;
use crate::config::{Keywords, valid_config};
use crate::error::{BindError, BindResult};
use crate::world::{PyWorld, world_arg};

/// A step's info dict: `bumped`, `danger`, `distance` (metres).
///
/// The keys are interned once (`intern!`) rather than built as three new strings per step.
fn info<'py>(py: Python<'py>, outcome: &sonarq::sim::StepOutcome) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item(intern!(py, "bumped"), outcome.bumped)?;
    d.set_item(intern!(py, "danger"), outcome.danger)?;
    d.set_item(intern!(py, "distance"), outcome.distance_m)?;
    Ok(d)
}

fn sim_error(err: SimError) -> BindError {
    match err {
        SimError::NeedsRecovery => BindError::State(err.to_string()),
        other => BindError::from(other),
    }
}

/// Reads an action: a non-negative integer (NumPy integers too).
fn action_arg(action: &Bound<'_, PyAny>, count: usize) -> BindResult<usize> {
    if action.is_instance_of::<pyo3::types::PyBool>() {
        return Err(BindError::Type("`action` must be an integer, got bool".into()));
    }
    let Ok(a) = action.extract::<i64>() else {
        let type_name = action.get_type().name().map_or_else(|_| "?".to_owned(), |n| n.to_string());
        return Err(BindError::Type(format!("`action` must be an integer, got {type_name}")));
    };
    usize::try_from(a)
        .ok()
        .filter(|&a| a < count)
        .ok_or_else(|| BindError::Value(format!("`action` must be in 0..{count}, got {a}")))
}

/// Reads a seed: an integer in `0..2**64` (NumPy integers too); anything else is a `ValueError`
/// (a negative or huge integer) or a `TypeError`.
pub fn seed_arg(seed: &Bound<'_, PyAny>) -> BindResult<u64> {
    if seed.is_instance_of::<pyo3::types::PyBool>() {
        return Err(BindError::Type("`seed` must be an integer, got bool".into()));
    }
    if let Ok(s) = seed.extract::<u64>() {
        return Ok(s);
    }
    if seed.extract::<i128>().is_ok() || seed.is_instance_of::<pyo3::types::PyInt>() {
        return Err(BindError::Value(format!("`seed` must be an integer in 0..2**64, got {seed}")));
    }
    let type_name = seed.get_type().name().map_or_else(|_| "?".to_owned(), |n| n.to_string());
    Err(BindError::Type(format!("`seed` must be an integer, got {type_name}")))
}

/// `Env.step`'s `(ranges, reward, failure, info)`.
type StepResult<'py> = (Bound<'py, PyArray1<f64>>, f64, bool, Bound<'py, PyDict>);

/// One robot in one world: actions in, sonar ranges (metres) and a sparse penalty out.
#[pyclass(name = "Env", module = "sonarq._sonarq")]
pub struct PyEnv {
    pub(crate) inner: Env,
    seed: u64,
    external_resets: u64,
    escapes: u64,
    escape_resets: u64,
    escape_failures: u64,
    last_recovery: RecoveryOutcome,
}

#[pymethods]
impl PyEnv {
    /// `Env(world, *, config=None, **keywords)`: `config` is a TOML file's path or a dict shaped
    /// like one; keywords are its top-level keys (`seed=`, `env={"sonar": {"rays": 3}}`, ...).
    #[new]
    #[pyo3(signature = (world, *, config = None, **keywords))]
    fn new(
        py: Python<'_>,
        world: &Bound<'_, PyAny>,
        config: Option<&Bound<'_, PyAny>>,
        keywords: Option<&Bound<'_, PyDict>>,
    ) -> BindResult<Self> {
        let world = world_arg(world)?;
        let config = valid_config(py, config, keywords, Keywords::Run)?;
        let seed = config.seed;
        let env = Env::new(world.world, config.into_inner().env, seed)?;
        Ok(Self {
            inner: env,
            seed,
            external_resets: 0,
            escapes: 0,
            escape_resets: 0,
            escape_failures: 0,
            last_recovery: RecoveryOutcome::default(),
        })
    }

    /// Back to the start pose (or a seeded random free pose); `seed` first reseeds the RNG.
    #[pyo3(signature = (*, seed = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<&Bound<'py, PyAny>>,
    ) -> BindResult<Bound<'py, PyArray1<f64>>> {
        if let Some(seed) = seed.filter(|s| !s.is_none()).map(seed_arg).transpose()? {
            self.seed = seed;
            self.inner.reseed(seed);
        }
        Ok(PyArray1::from_slice(py, self.inner.reset()?))
    }

    /// To a seeded random free pose in the safe zone.
    fn reset_random<'py>(&mut self, py: Python<'py>) -> BindResult<Bound<'py, PyArray1<f64>>> {
        Ok(PyArray1::from_slice(py, self.inner.reset_random()?))
    }

    /// Executes an action: `(ranges, reward, failure, info)`.
    fn step<'py>(&mut self, py: Python<'py>, action: &Bound<'py, PyAny>) -> BindResult<StepResult<'py>> {
        let action = action_arg(action, self.inner.num_actions())?;
        let outcome = self.inner.step(action).map_err(sim_error)?;
        let info = info(py, &outcome).map_err(|e| BindError::State(e.to_string()))?;
        Ok((PyArray1::from_slice(py, self.inner.readings()), outcome.reward, outcome.failure, info))
    }

    /// Runs the recovery rules (and the failure-loop escape, when enabled) after a failure and
    /// returns the new ranges; `last_recovery` tells what it did.
    fn recover<'py>(&mut self, py: Python<'py>) -> BindResult<Bound<'py, PyArray1<f64>>> {
        let outcome = self.inner.recover()?;
        self.external_resets += u64::from(outcome.external_reset);
        self.escapes += u64::from(outcome.escaped);
        self.escape_resets += u64::from(outcome.escape_reset);
        self.escape_failures += outcome.escape_failures as u64;
        self.last_recovery = outcome;
        Ok(PyArray1::from_slice(py, self.inner.readings()))
    }

    /// What the latest `recover()` did: `moves`, `external_reset`, `escaped`, `escape_reset`,
    /// `escape_moves`, `escape_failures`, `escape_collisions` (all 0 / false before the first).
    #[getter]
    fn last_recovery<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let r = &self.last_recovery;
        let d = PyDict::new(py);
        d.set_item(intern!(py, "moves"), r.moves)?;
        d.set_item(intern!(py, "external_reset"), r.external_reset)?;
        d.set_item(intern!(py, "escaped"), r.escaped)?;
        d.set_item(intern!(py, "escape_reset"), r.escape_reset)?;
        d.set_item(intern!(py, "escape_moves"), r.escape_moves)?;
        d.set_item(intern!(py, "escape_failures"), r.escape_failures)?;
        d.set_item(intern!(py, "escape_collisions"), r.escape_collisions)?;
        Ok(d)
    }

    /// Places the robot at `(x, y, theta)` and returns the ranges there.
    fn set_pose<'py>(
        &mut self,
        py: Python<'py>,
        x: f64,
        y: f64,
        theta: f64,
    ) -> BindResult<Bound<'py, PyArray1<f64>>> {
        Ok(PyArray1::from_slice(py, self.inner.set_pose(Pose::new(x, y, theta))?))
    }

    /// The robot's pose `(x, y, theta)`, metres and radians.
    #[getter]
    fn pose(&self) -> (f64, f64, f64) {
        let p = self.inner.pose();
        (p.x, p.y, p.theta)
    }

    /// The latest ranges, metres (a copy).
    #[getter]
    fn ranges<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.readings())
    }

    /// Distance from the robot's footprint to the nearest obstacle, metres.
    #[getter]
    fn clearance(&self) -> f64 {
        self.inner.world().footprint_clearance(self.inner.robot(), self.inner.pose())
    }

    /// Whether a failure awaits `recover()`.
    #[getter]
    fn failed(&self) -> bool {
        self.inner.is_failed()
    }

    /// Recoveries that gave up and placed the robot at a random free pose.
    #[getter]
    fn external_resets(&self) -> u64 {
        self.external_resets
    }

    /// Failure-loop escape manoeuvres run.
    #[getter]
    fn escapes(&self) -> u64 {
        self.escapes
    }

    /// Failure-loop escapes that placed the robot at a random free pose.
    #[getter]
    fn escape_resets(&self) -> u64 {
        self.escape_resets
    }

    /// Failures of escape moves (bumper or danger zone during a manoeuvre).
    #[getter]
    fn escape_failures(&self) -> u64 {
        self.escape_failures
    }

    /// Number of actions.
    #[getter]
    fn n_actions(&self) -> usize {
        self.inner.num_actions()
    }

    /// Number of sonars.
    #[getter]
    fn n_sonars(&self) -> usize {
        self.inner.num_sonars()
    }

    /// Sonar maximum range, metres.
    #[getter]
    fn max_range(&self) -> f64 {
        self.inner.sonar().max_range_m()
    }

    /// The seed of the current RNG stream.
    #[getter]
    fn seed(&self) -> u64 {
        self.seed
    }

    /// The robot's outline in the world frame at its pose, shape (P, 2).
    fn outline<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyArray2<f64>>> {
        let rows: Vec<Vec<f64>> =
            self.inner.robot().outline_at(self.inner.pose()).iter().map(|p| p.to_vec()).collect();
        crate::arrays::rows_to_array(py, &rows)
    }

    /// Sonar mounts `(x, y, heading)` in the robot frame (metres, radians), shape (S, 3).
    fn sonar_poses<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyArray2<f64>>> {
        let rows: Vec<Vec<f64>> = self
            .inner
            .robot()
            .sonars()
            .iter()
            .map(|m| vec![m.x_m, m.y_m, m.heading_deg.to_radians()])
            .collect();
        crate::arrays::rows_to_array(py, &rows)
    }

    /// The world.
    #[getter]
    fn world(&self) -> PyWorld {
        PyWorld {
            inner: sonarq::LoadedWorld::new(Arc::clone(self.inner.world()), self.inner.world().source()),
        }
    }
}

/// B environments stepped in parallel (GIL released), bit-identical to stepping them one by one.
#[pyclass(name = "VecEnv", module = "sonarq._sonarq")]
pub struct PyVecEnv {
    inner: VecEnv,
}

/// A fresh `(rows, cols)` array copied from row-major `flat` (one allocation).
fn batch<'py>(
    py: Python<'py>,
    flat: &[f64],
    rows: usize,
    cols: usize,
) -> BindResult<Bound<'py, PyArray2<f64>>> {
    let view = ArrayView2::from_shape((rows, cols), flat).map_err(|e| BindError::Value(e.to_string()))?;
    Ok(view.to_pyarray(py))
}

/// The batch's actions as indices: `int64` arrays are read in place, anything else through the
/// float conversion; either way the same checks and the same errors.
fn batch_actions(actions: &Bound<'_, PyAny>, n: usize, count: usize) -> BindResult<Vec<usize>> {
    let invalid =
        |a: f64| BindError::Value(format!("every action must be an integer in 0..{count}, got {a}"));
    let wrong_shape =
        |shape: &[usize]| BindError::Value(format!("`actions` must have shape ({n},), got {shape:?}"));
    if let Ok(ints) = actions.extract::<PyReadonlyArray1<'_, i64>>() {
        if ints.len() != n {
            return Err(wrong_shape(ints.shape()));
        }
        return ints
            .as_array()
            .iter()
            .map(|&a| usize::try_from(a).ok().filter(|&a| a < count).ok_or_else(|| invalid(a as f64)))
            .collect();
    }
    let array = float_array(actions, "actions")?;
    let view = array.as_array();
    if view.ndim() != 1 || view.len() != n {
        return Err(wrong_shape(view.shape()));
    }
    view.iter()
        .map(
            |&a| {
                if a.fract() != 0.0 || a < 0.0 || a >= count as f64 {
                    Err(invalid(a))
                } else {
                    Ok(a as usize)
                }
            },
        )
        .collect()
}

#[pymethods]
impl PyVecEnv {
    /// `VecEnv(world, n, *, config=None, **keywords)`, keywords as for `Env`.
    #[new]
    #[pyo3(signature = (world, n, *, config = None, **keywords))]
    fn new(
        py: Python<'_>,
        world: &Bound<'_, PyAny>,
        n: usize,
        config: Option<&Bound<'_, PyAny>>,
        keywords: Option<&Bound<'_, PyDict>>,
    ) -> BindResult<Self> {
        if n == 0 {
            return Err(BindError::Value("`n` must be at least 1".into()));
        }
        let world = world_arg(world)?;
        let config = valid_config(py, config, keywords, Keywords::Run)?;
        Ok(Self { inner: VecEnv::new(&world.world, &config.env, n, config.seed)? })
    }

    /// Resets every environment; ranges of shape (n, sonars).
    fn reset<'py>(&mut self, py: Python<'py>) -> BindResult<Bound<'py, PyArray2<f64>>> {
        let (n, s) = (self.inner.len(), self.inner.num_sonars());
        let flat = self.inner.reset()?.to_vec();
        batch(py, &flat, n, s)
    }

    /// Steps every environment: `(ranges (n, S), rewards (n,), failures (n,), bumped (n,))`.
    #[expect(clippy::type_complexity, reason = "the Python tuple of four arrays")]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
    ) -> BindResult<(
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
    )> {
        let n = self.inner.len();
        let acts = batch_actions(actions, n, self.inner.num_actions())?;
        let inner = &mut self.inner;
        py.detach(|| inner.step(&acts).map(|_| ()))?;
        let outcomes = self.inner.outcomes();
        let ranges = batch(py, self.inner.readings(), n, self.inner.num_sonars())?;
        Ok((
            ranges,
            PyArray1::from_iter(py, outcomes.iter().map(|o| o.reward)),
            PyArray1::from_iter(py, outcomes.iter().map(|o| o.failure)),
            PyArray1::from_iter(py, outcomes.iter().map(|o| o.bumped)),
        ))
    }

    /// Poses of every environment, shape (n, 3).
    #[getter]
    fn poses<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyArray2<f64>>> {
        let flat: Vec<f64> = self
            .inner
            .envs()
            .iter()
            .flat_map(|e| {
                let p = e.pose();
                [p.x, p.y, p.theta]
            })
            .collect();
        batch(py, &flat, self.inner.len(), 3)
    }

    /// Number of environments.
    fn __len__(&self) -> usize {
        self.inner.len()
    }

    /// Number of actions.
    #[getter]
    fn n_actions(&self) -> usize {
        self.inner.num_actions()
    }

    /// Number of sonars.
    #[getter]
    fn n_sonars(&self) -> usize {
        self.inner.num_sonars()
    }

    /// Sonar maximum range, metres.
    #[getter]
    fn max_range(&self) -> f64 {
        self.inner.envs().first().map_or(0.0, |e| e.sonar().max_range_m())
    }
}
