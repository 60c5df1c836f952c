//! `sonarq.World`: a loaded world's geometry, passed to `Env`, `VecEnv` and `train` as a value.

use std::path::PathBuf;
use std::sync::Arc;

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};
use sonarq::LoadedWorld;
use sonarq::sim::{GenKind, GenParams, GenSpec, MoverMode, MoverShape, World};
use sonarq::worlds::shipped_names;

use crate::arrays::rows_to_array;
use crate::error::{BindError, BindResult, from_facade};
use crate::snapshot::{Reduced, WorldSnapshot, reduce};

/// A world: walls and shapes as segments, bounds, and an optional start pose.
#[pyclass(name = "World", module = "sonarq._sonarq", frozen)]
pub struct PyWorld {
    pub(crate) inner: LoadedWorld,
}

/// A world argument: a `World` (used as it is, never re-read), or a path / shipped name /
/// generated world's spec as `str` or `os.PathLike`.
pub fn world_arg(world: &Bound<'_, PyAny>) -> BindResult<LoadedWorld> {
    if let Ok(w) = world.cast::<PyWorld>() {
        return Ok(w.get().inner.clone());
    }
    LoadedWorld::resolve(&spec_arg(world)?).map_err(from_facade)
}

/// The worlds of a `train(world=...)` argument: one world argument ([`world_arg`]) or a list of
/// them, where every `str` may also name a family of generated worlds (`gen:maze:0..4`).
pub fn worlds_arg(world: &Bound<'_, PyAny>) -> BindResult<Vec<LoadedWorld>> {
    let one = |w: &Bound<'_, PyAny>| -> BindResult<Vec<LoadedWorld>> {
        if w.cast::<PyWorld>().is_ok() {
            return Ok(vec![world_arg(w)?]);
        }
        LoadedWorld::resolve_all(&spec_arg(w)?).map_err(from_facade)
    };
    let worlds = match world.cast::<PyList>() {
        Ok(list) => list.iter().try_fold(Vec::new(), |mut all, w| -> BindResult<Vec<LoadedWorld>> {
            all.extend(one(&w)?);
            Ok(all)
        })?,
        Err(_) => one(world)?,
    };
    if worlds.is_empty() {
        return Err(BindError::Value("`world` is an empty list: give at least one world".into()));
    }
    Ok(worlds)
}

/// A world argument that is not a `World`, as text: a `str`, or an `os.PathLike`'s path.
fn spec_arg(world: &Bound<'_, PyAny>) -> BindResult<String> {
    let spec = if let Ok(s) = world.cast::<PyString>() {
        s.to_string()
    } else if let Ok(path) = world.extract::<PathBuf>() {
        path.display().to_string()
    } else {
        return Err(BindError::Type(
            "`world` must be a sonarq.World, a path, a shipped world's name or a gen:<kind>:<seed> spec"
                .into(),
        ));
    };
    Ok(spec)
}

#[pymethods]
impl PyWorld {
    /// Loads a world file of any supported format, or a shipped world by name.
    #[staticmethod]
    fn load(path: &Bound<'_, PyAny>) -> BindResult<Self> {
        Ok(Self { inner: world_arg(path)? })
    }

    /// Parses a world in the native TOML format; `source` labels it in errors and summaries.
    #[staticmethod]
    #[pyo3(signature = (text, *, source = "<string>"))]
    fn from_toml(text: &str, source: &str) -> BindResult<Self> {
        let world = World::from_toml_str(text, source)?;
        Ok(Self { inner: LoadedWorld::new(Arc::new(world), source) })
    }

    /// Generates a world of `kind` (`maze`, `rooms`, `hall`, `network`) from `seed`; keywords
    /// are the kind's parameters (`width=1.4`, `cols=8`, ...). The same arguments give the same
    /// world bit for bit; its name and source are the canonical spec (`gen:maze:3:width=1.4`).
    #[staticmethod]
    #[pyo3(signature = (kind, seed, **params))]
    fn generate(kind: &str, seed: u64, params: Option<&Bound<'_, PyDict>>) -> BindResult<Self> {
        let kind: GenKind = kind.parse()?;
        let mut values = GenParams::new();
        for (key, value) in params.iter().flat_map(|p| p.iter()) {
            let key: String =
                key.extract().map_err(|_| BindError::Type("parameter names must be str".into()))?;
            let number: f64 = value.extract().map_err(|_| {
                BindError::Type(format!("parameter {kind}.{key} must be a number, got {value}"))
            })?;
            values.set(key, number);
        }
        let spec = GenSpec { kind, seed, params: values };
        Ok(Self { inner: LoadedWorld::generated(&spec).map_err(from_facade)? })
    }

    /// The kinds of generated worlds and their parameters, in the order of the docs:
    /// `{kind: {key: (default, min, max)}}`.
    #[staticmethod]
    fn generated_kinds(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        let kinds = PyDict::new(py);
        for kind in GenKind::ALL {
            let params = PyDict::new(py);
            for d in kind.params() {
                params.set_item(d.key, (d.default, d.min, d.max))?;
            }
            kinds.set_item(kind.name(), params)?;
        }
        Ok(kinds)
    }

    /// The names of the worlds shipped with sonarq.
    #[staticmethod]
    fn shipped() -> Vec<&'static str> {
        shipped_names()
    }

    /// The world's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.world.name().to_owned()
    }

    /// Where the world came from: `shipped:<name>`, a file's canonical path, or the `source` it
    /// was given.
    #[getter]
    fn source(&self) -> String {
        self.inner.source.clone()
    }

    /// `[x_min, y_min, x_max, y_max]` in metres.
    #[getter]
    fn bounds<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let b = self.inner.world.bounds();
        PyArray1::from_slice(py, &[b.min_x, b.min_y, b.max_x, b.max_y])
    }

    /// Every obstacle outline as segments `[x1, y1, x2, y2]`, shape (K, 4), metres.
    #[getter]
    fn segments<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyArray2<f64>>> {
        let rows: Vec<Vec<f64>> = self.inner.world.segments().iter().map(|s| s.to_vec()).collect();
        if rows.is_empty() {
            return Ok(PyArray2::zeros(py, [0, 4], false));
        }
        rows_to_array(py, &rows)
    }

    /// The start pose `(x, y, theta)` (metres, radians), or None.
    #[getter]
    fn start(&self) -> Option<(f64, f64, f64)> {
        self.inner.world.start().map(|p| (p.x, p.y, p.theta))
    }

    /// The moving obstacles, one dict each: `shape` (`"circle"` with `radius`, or `"box"` with
    /// `size` `(width, height)`, metres), `waypoints` (a list of `(x, y)`), `speed_mps` and
    /// `mode` (`"loop"`, `"bounce"` or `"wander"`).
    #[getter]
    fn movers<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.inner
            .world
            .movers()
            .iter()
            .map(|m| {
                let d = PyDict::new(py);
                match m.shape {
                    MoverShape::Circle { radius } => {
                        d.set_item("shape", "circle")?;
                        d.set_item("radius", radius)?;
                    }
                    MoverShape::Box { size } => {
                        d.set_item("shape", "box")?;
                        d.set_item("size", (size[0], size[1]))?;
                    }
                }
                let waypoints: Vec<(f64, f64)> = m.waypoints.iter().map(|p| (p[0], p[1])).collect();
                d.set_item("waypoints", waypoints)?;
                d.set_item("speed_mps", m.speed_mps)?;
                let mode = match m.mode {
                    MoverMode::Loop => "loop",
                    MoverMode::Bounce => "bounce",
                    MoverMode::Wander => "wander",
                };
                d.set_item("mode", mode)?;
                Ok(d)
            })
            .collect()
    }

    /// Rebuilds a pickled `World` from its bytes (what `__reduce__` gives `pickle`).
    #[staticmethod]
    fn _from_snapshot(bytes: &[u8]) -> BindResult<Self> {
        let snapshot = WorldSnapshot::from_bytes(bytes)?;
        let world = World::from_definition(snapshot.world)?;
        Ok(Self { inner: LoadedWorld::new(Arc::new(world), snapshot.source) })
    }

    /// `pickle` support: the world by value (its definition), never re-read from its source.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> BindResult<Reduced<'py>> {
        let inner = &slf.get().inner;
        let bytes =
            WorldSnapshot { world: inner.world.definition(), source: inner.source.clone() }.to_bytes()?;
        reduce(slf, &bytes)
    }

    fn __repr__(&self) -> String {
        format!("World({:?}, {} segments)", self.inner.world.name(), self.inner.world.segments().len())
    }
}
