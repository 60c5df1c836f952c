//! `sonarq.VecEnv`: B environments stepped in parallel, with next-step resets for Gymnasium's
//! vector API, per-environment seeds, recovery counters and pickling.

use numpy::ndarray::ArrayView2;
use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyUntypedArrayMethods, ToPyArray};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sonarq::sim::{RecoveryOutcome, StepOutcome, VecEnv};

use crate::arrays::float_array;
use crate::config::{Keywords, valid_config};
use crate::env::{recovery_fields, seed_arg};
use crate::error::{BindError, BindResult};
use crate::snapshot::{Counters, EnvSlot, Reduced, SNAPSHOT_VERSION, Snapshot, reduce};
use crate::world::world_arg;

/// B environments stepped in parallel (GIL released), bit-identical to stepping them one by one.
///
/// `copy.deepcopy` and `pickle` carry every environment's running state.
#[pyclass(name = "VecEnv", module = "sonarq._sonarq")]
#[derive(Clone)]
pub struct PyVecEnv {
    inner: VecEnv,
    seed: u64,
    counters: Vec<Counters>,
    last_recovery: Vec<RecoveryOutcome>,
}

/// A fresh `(rows, cols)` array copied from row-major `flat` (one allocation).
pub(crate) fn batch<'py>(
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
pub(crate) fn batch_actions(actions: &Bound<'_, PyAny>, n: usize, count: usize) -> BindResult<Vec<usize>> {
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

/// A `(n,)` boolean mask: a NumPy bool array, or any sequence of Python bools.
pub(crate) fn batch_mask(mask: &Bound<'_, PyAny>, n: usize, name: &str) -> BindResult<Vec<bool>> {
    let values: Vec<bool> = if let Ok(array) = mask.extract::<PyReadonlyArray1<'_, bool>>() {
        array.as_array().to_vec()
    } else {
        mask.extract().map_err(|_| BindError::Type(format!("`{name}` must be a sequence of bools")))?
    };
    if values.len() != n {
        return Err(BindError::Value(format!("`{name}` must have shape ({n},), got ({},)", values.len())));
    }
    Ok(values)
}

/// The `last_recoveries` dict of a batch: `recovered` as a `(n,)` bool array, and the
/// recoveries' fields as `(n,)` arrays (zero where none ran).
pub(crate) fn recoveries_dict<'py>(
    py: Python<'py>,
    recoveries: &[Option<RecoveryOutcome>],
) -> PyResult<Bound<'py, PyDict>> {
    let all: Vec<RecoveryOutcome> = recoveries.iter().map(|r| r.unwrap_or_default()).collect();
    let d = recovery_fields(
        py,
        &all,
        |v| PyArray1::from_iter(py, v.into_iter().map(|c| c as i64)),
        |v| PyArray1::from_vec(py, v),
    )?;
    d.set_item(intern!(py, "recovered"), PyArray1::from_iter(py, recoveries.iter().map(Option::is_some)))?;
    Ok(d)
}

/// `VecEnv.step_or_reset`'s `(ranges, rewards, failures, bumped, danger, distance)`.
type StepOrResetResult<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<f64>>,
);

impl PyVecEnv {
    /// Counts the recoveries of the last step into the counters and `last_recovery`.
    fn count_recoveries(&mut self) {
        for ((recovery, counters), last) in
            self.inner.recoveries().iter().zip(&mut self.counters).zip(&mut self.last_recovery)
        {
            if let Some(r) = recovery {
                counters.add(r);
                *last = *r;
            }
        }
    }

    /// Steps (or, for `None`, reset-steps) every environment with the GIL released, counts the
    /// recoveries, and returns the readings and the outcomes' fields as arrays.
    fn run<'py>(&mut self, py: Python<'py>, acts: &[Option<usize>]) -> BindResult<StepOrResetResult<'py>> {
        let inner = &mut self.inner;
        py.detach(|| inner.step_or_reset(acts).map(|_| ()))?;
        self.count_recoveries();
        let outcomes = self.inner.outcomes();
        Ok((
            self.ranges(py)?,
            field(py, outcomes, |o| o.reward),
            field(py, outcomes, |o| o.failure),
            field(py, outcomes, |o| o.bumped),
            field(py, outcomes, |o| o.danger),
            field(py, outcomes, |o| o.distance_m),
        ))
    }

    /// The readings as a fresh `(n, sonars)` array.
    fn ranges<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyArray2<f64>>> {
        batch(py, self.inner.readings(), self.inner.len(), self.inner.num_sonars())
    }
}

/// One field of every outcome as a `(n,)` array.
fn field<'py, T: numpy::Element>(
    py: Python<'py>,
    outcomes: &[StepOutcome],
    f: fn(&StepOutcome) -> T,
) -> Bound<'py, PyArray1<T>> {
    PyArray1::from_iter(py, outcomes.iter().map(f))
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
        Ok(Self {
            inner: VecEnv::new(&world.world, &config.env, n, config.seed)?,
            seed: config.seed,
            counters: vec![Counters::default(); n],
            last_recovery: vec![RecoveryOutcome::default(); n],
        })
    }

    /// Rebuilds a pickled `VecEnv` from its snapshot bytes (what `__reduce__` gives `pickle`).
    #[staticmethod]
    fn _from_snapshot(bytes: &[u8]) -> BindResult<Self> {
        let snapshot = Snapshot::from_bytes(bytes)?;
        let world = snapshot.world()?;
        let Some(seed) = snapshot.slots.first().map(|s| s.seed) else {
            return Err(BindError::Value("a VecEnv snapshot holds no environment".into()));
        };
        let mut inner = VecEnv::new(&world, &snapshot.config, snapshot.slots.len(), seed)?;
        let counters = snapshot.slots.iter().map(|s| s.counters).collect();
        let last_recovery = snapshot.slots.iter().map(|s| s.last_recovery).collect();
        inner.set_states(snapshot.slots.into_iter().map(|s| s.state).collect())?;
        Ok(Self { inner, seed, counters, last_recovery })
    }

    /// `pickle` support: the snapshot's bytes, rebuilt by `VecEnv._from_snapshot`.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> BindResult<Reduced<'py>> {
        let this = slf.borrow();
        let Some(first) = this.inner.envs().first() else {
            return Err(BindError::State("an empty VecEnv cannot be pickled".into()));
        };
        let world = first.world();
        let slots = this
            .inner
            .states()
            .into_iter()
            .zip(&this.counters)
            .zip(&this.last_recovery)
            .map(|((state, &counters), &last_recovery)| EnvSlot {
                state,
                seed: this.seed,
                counters,
                last_recovery,
            })
            .collect();
        let snapshot = Snapshot {
            version: SNAPSHOT_VERSION,
            world: world.definition(),
            world_source: world.source().to_owned(),
            config: first.config().clone(),
            slots,
        };
        reduce(slf, &snapshot.to_bytes()?)
    }

    /// A copy with its own running states (the world, which never changes, is shared).
    fn __copy__(&self) -> Self {
        self.clone()
    }

    /// As `__copy__`: nothing of a `VecEnv` is shared but its immutable world.
    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.clone()
    }

    /// Resets every environment to the world's start pose (or a seeded random free pose when
    /// it has none); ranges of shape (n, sonars).
    fn reset<'py>(&mut self, py: Python<'py>) -> BindResult<Bound<'py, PyArray2<f64>>> {
        self.inner.reset()?;
        self.ranges(py)
    }

    /// Puts every environment at a seeded random free pose in the safe zone; ranges (n, sonars).
    fn reset_random<'py>(&mut self, py: Python<'py>) -> BindResult<Bound<'py, PyArray2<f64>>> {
        self.inner.reset_random()?;
        self.ranges(py)
    }

    /// Re-seeds environment `i` with `seeds[i]`, as `Env.reset(seed=seeds[i])` would (the
    /// poses are left alone): environment `i` then draws exactly as a lone `Env` so seeded.
    fn reseed(&mut self, seeds: &Bound<'_, PyAny>) -> BindResult<()> {
        let seeds = seeds
            .try_iter()
            .map_err(|_| BindError::Type("`seeds` must be a sequence of integers".into()))?
            .map(|s| s.map_err(BindError::Python).and_then(|s| seed_arg(&s)))
            .collect::<BindResult<Vec<u64>>>()?;
        self.inner.reseed(&seeds)?;
        Ok(())
    }

    /// Steps every environment: `(ranges (n, S), rewards (n,), failures (n,), bumped (n,))`; a
    /// failed environment recovers first.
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
        let acts = batch_actions(actions, self.inner.len(), self.inner.num_actions())?;
        let acts: Vec<Option<usize>> = acts.into_iter().map(Some).collect();
        let (ranges, rewards, failures, bumped, ..) = self.run(py, &acts)?;
        Ok((ranges, rewards, failures, bumped))
    }

    /// Steps environment `i` with `actions[i]`, or, where `resets[i]`, takes a *reset step*: it
    /// recovers if it failed (see `last_recoveries`) and otherwise stays where it is, with reward
    /// 0 and nothing driven. `(ranges (n, S), rewards, failures, bumped, danger, distance)`.
    fn step_or_reset<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
        resets: &Bound<'py, PyAny>,
    ) -> BindResult<StepOrResetResult<'py>> {
        let n = self.inner.len();
        let acts = batch_actions(actions, n, self.inner.num_actions())?;
        let resets = batch_mask(resets, n, "resets")?;
        let acts: Vec<Option<usize>> = acts.into_iter().zip(resets).map(|(a, r)| (!r).then_some(a)).collect();
        self.run(py, &acts)
    }

    /// The recoveries run by the last step: `recovered` (n,) bool, and `moves`, `external_reset`,
    /// `escaped`, `escape_reset`, `escape_moves`, `escape_failures`, `escape_collisions` as (n,)
    /// arrays (zero where `recovered` is false).
    #[getter]
    fn last_recoveries<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        recoveries_dict(py, self.inner.recoveries())
    }

    /// The recovery counters of every environment as `(n,)` `uint64` arrays:
    /// `external_resets` (recoveries that ended at a random free pose), `escapes` (failure-loop
    /// escape manoeuvres), `escape_resets` (escapes that ended at a random free pose) and
    /// `escape_failures` (failures of escape moves), as `Env`'s attributes of those names.
    #[getter]
    fn counters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let counter = |f: fn(&Counters) -> u64| PyArray1::from_iter(py, self.counters.iter().map(f));
        let d = PyDict::new(py);
        d.set_item(intern!(py, "external_resets"), counter(|c| c.external_resets))?;
        d.set_item(intern!(py, "escapes"), counter(|c| c.escapes))?;
        d.set_item(intern!(py, "escape_resets"), counter(|c| c.escape_resets))?;
        d.set_item(intern!(py, "escape_failures"), counter(|c| c.escape_failures))?;
        Ok(d)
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

    /// A copy of environment `index` as a lone `Env` (its state, seed and counters), e.g. to
    /// render it.
    fn env(&self, index: usize) -> BindResult<crate::env::PyEnv> {
        let n = self.inner.len();
        let Some(env) = self.inner.envs().get(index) else {
            return Err(BindError::Value(format!("`index` must be in 0..{n}, got {index}")));
        };
        Ok(crate::env::PyEnv::from_parts(
            env.clone(),
            self.seed,
            self.counters[index],
            self.last_recovery[index],
        ))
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
