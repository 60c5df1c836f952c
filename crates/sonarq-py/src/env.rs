//! `sonarq.Env`: the simulator from Python, one robot at a time.

use std::sync::Arc;

use numpy::{PyArray1, PyArray2};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sonarq::sim::{Env, Pose, RecoveryOutcome, SimError};

use crate::arrays::rows_to_array;
use crate::config::{Keywords, valid_config};
use crate::error::{BindError, BindResult};
use crate::snapshot::{Counters, EnvSlot, Reduced, SNAPSHOT_VERSION, Snapshot, reduce};
use crate::world::{PyWorld, world_arg};

/// A step's info dict: `bumped`, `danger`, `distance` (metres) — the keys `VecEnv` gives too.
///
/// The keys are interned once (`intern!`) rather than built as three new strings per step.
fn info<'py>(py: Python<'py>, outcome: &sonarq::sim::StepOutcome) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item(intern!(py, "bumped"), outcome.bumped)?;
    d.set_item(intern!(py, "danger"), outcome.danger)?;
    d.set_item(intern!(py, "distance"), outcome.distance_m)?;
    Ok(d)
}

/// The fields of recoveries as a dict (`moves`, `external_reset`, `escaped`, `escape_reset`,
/// `escape_moves`, `escape_failures`, `escape_collisions`), each list of counts made a value by
/// `counts` and each list of flags by `flags` (one recovery's Python ints and bools, or a
/// batch's arrays).
pub fn recovery_fields<'py, C: IntoPyObject<'py>, F: IntoPyObject<'py>>(
    py: Python<'py>,
    recoveries: &[RecoveryOutcome],
    counts: impl Fn(Vec<usize>) -> C,
    flags: impl Fn(Vec<bool>) -> F,
) -> PyResult<Bound<'py, PyDict>> {
    let count = |f: fn(&RecoveryOutcome) -> usize| counts(recoveries.iter().map(f).collect());
    let flag = |f: fn(&RecoveryOutcome) -> bool| flags(recoveries.iter().map(f).collect());
    let d = PyDict::new(py);
    d.set_item(intern!(py, "moves"), count(|r| r.moves))?;
    d.set_item(intern!(py, "external_reset"), flag(|r| r.external_reset))?;
    d.set_item(intern!(py, "escaped"), flag(|r| r.escaped))?;
    d.set_item(intern!(py, "escape_reset"), flag(|r| r.escape_reset))?;
    d.set_item(intern!(py, "escape_moves"), count(|r| r.escape_moves))?;
    d.set_item(intern!(py, "escape_failures"), count(|r| r.escape_failures))?;
    d.set_item(intern!(py, "escape_collisions"), count(|r| r.escape_collisions))?;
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
///
/// `copy.deepcopy` and `pickle` carry its whole running state (see [`crate::snapshot`]).
#[pyclass(name = "Env", module = "sonarq._sonarq")]
#[derive(Clone)]
pub struct PyEnv {
    pub(crate) inner: Env,
    seed: u64,
    counters: Counters,
    last_recovery: RecoveryOutcome,
}

impl PyEnv {
    /// An `Env` wrapping `inner` with the binding's bookkeeping (e.g. one of a `VecEnv`'s).
    pub(crate) fn from_parts(
        inner: Env,
        seed: u64,
        counters: Counters,
        last_recovery: RecoveryOutcome,
    ) -> Self {
        Self { inner, seed, counters, last_recovery }
    }

    /// The snapshot of this environment ([`Snapshot`] with one slot).
    fn snapshot(&self) -> Snapshot {
        let world = self.inner.world();
        Snapshot {
            version: SNAPSHOT_VERSION,
            world: world.definition(),
            world_source: world.source().to_owned(),
            config: self.inner.config().clone(),
            slots: vec![EnvSlot {
                state: self.inner.state(),
                seed: self.seed,
                counters: self.counters,
                last_recovery: self.last_recovery,
            }],
        }
    }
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
            counters: Counters::default(),
            last_recovery: RecoveryOutcome::default(),
        })
    }

    /// Rebuilds a pickled `Env` from its snapshot bytes (what `__reduce__` gives `pickle`).
    #[staticmethod]
    fn _from_snapshot(bytes: &[u8]) -> BindResult<Self> {
        let snapshot = Snapshot::from_bytes(bytes)?;
        let world = snapshot.world()?;
        let [slot] = <[EnvSlot; 1]>::try_from(snapshot.slots).map_err(|slots| {
            BindError::Value(format!("an Env snapshot holds one environment, this one {}", slots.len()))
        })?;
        let mut inner = Env::new(world, snapshot.config, slot.seed)?;
        inner.set_state(slot.state)?;
        Ok(Self { inner, seed: slot.seed, counters: slot.counters, last_recovery: slot.last_recovery })
    }

    /// `pickle` support: the snapshot's bytes, rebuilt by `Env._from_snapshot`.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> BindResult<Reduced<'py>> {
        let bytes = slf.borrow().snapshot().to_bytes()?;
        reduce(slf, &bytes)
    }

    /// A copy with its own running state (the world, which never changes, is shared).
    fn __copy__(&self) -> Self {
        self.clone()
    }

    /// As `__copy__`: nothing of an `Env` is shared but its immutable world.
    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.clone()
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
        self.counters.add(&outcome);
        self.last_recovery = outcome;
        Ok(PyArray1::from_slice(py, self.inner.readings()))
    }

    /// What the latest `recover()` did: `moves`, `external_reset`, `escaped`, `escape_reset`,
    /// `escape_moves`, `escape_failures`, `escape_collisions` (all 0 / false before the first).
    #[getter]
    fn last_recovery<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let r = std::slice::from_ref(&self.last_recovery);
        recovery_fields(py, r, |v: Vec<usize>| v[0], |v: Vec<bool>| v[0])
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

    /// Every mover's centre `(x, y)`, metres, shape (M, 2), in the order of `World.movers`.
    #[getter]
    fn mover_positions<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyArray2<f64>>> {
        let rows: Vec<Vec<f64>> = self.inner.mover_positions().iter().map(|p| p.to_vec()).collect();
        if rows.is_empty() {
            return Ok(PyArray2::zeros(py, [0, 2], false));
        }
        rows_to_array(py, &rows)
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
        self.counters.external_resets
    }

    /// Failure-loop escape manoeuvres run.
    #[getter]
    fn escapes(&self) -> u64 {
        self.counters.escapes
    }

    /// Failure-loop escapes that placed the robot at a random free pose.
    #[getter]
    fn escape_resets(&self) -> u64 {
        self.counters.escape_resets
    }

    /// Failures of escape moves (bumper or danger zone during a manoeuvre).
    #[getter]
    fn escape_failures(&self) -> u64 {
        self.counters.escape_failures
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

    /// Sonar beam width (the cone's full opening), radians.
    #[getter]
    fn beam_width(&self) -> f64 {
        self.inner.config().sonar.beam_width_deg.to_radians()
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
