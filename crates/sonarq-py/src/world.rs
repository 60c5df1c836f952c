//! `sonarq.World`: a loaded world's geometry, passed to `Env`, `VecEnv` and `train` as a value.

use std::path::PathBuf;
use std::sync::Arc;

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyString;
use sonarq::LoadedWorld;
use sonarq::sim::World;
use sonarq::worlds::shipped_names;

use crate::arrays::rows_to_array;
use crate::error::{BindError, BindResult, from_facade};

/// A world: walls and shapes as segments, bounds, and an optional start pose.
#[pyclass(name = "World", module = "sonarq._sonarq", frozen)]
pub struct PyWorld {
    pub(crate) inner: LoadedWorld,
}

/// A world argument: a `World` (used as it is, never re-read), or a path / shipped name as
/// `str` or `os.PathLike`.
pub fn world_arg(world: &Bound<'_, PyAny>) -> BindResult<LoadedWorld> {
    if let Ok(w) = world.cast::<PyWorld>() {
        return Ok(w.get().inner.clone());
    }
    let spec = if let Ok(s) = world.cast::<PyString>() {
        s.to_string()
    } else if let Ok(path) = world.extract::<PathBuf>() {
        path.display().to_string()
    } else {
        return Err(BindError::Type(
            "`world` must be a sonarq.World, a path or a shipped world's name".into(),
        ));
    };
    LoadedWorld::resolve(&spec).map_err(from_facade)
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

    fn __repr__(&self) -> String {
        format!("World({:?}, {} segments)", self.inner.world.name(), self.inner.world.segments().len())
    }
}
