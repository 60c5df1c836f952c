//! `sonarq.World`: a loaded world's geometry.

use std::path::PathBuf;
use std::sync::Arc;

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use sonarq::sim::World;
use sonarq::worlds::shipped_names;

use crate::arrays::rows_to_array;
use crate::error::{BindResult, from_facade};

/// A world: walls and shapes as segments, bounds, and an optional start pose.
#[pyclass(name = "World", module = "sonarq._sonarq", frozen)]
pub struct PyWorld {
    pub(crate) inner: Arc<World>,
    pub(crate) source: String,
}

#[pymethods]
impl PyWorld {
    /// Loads a world file of any supported format, or a shipped world by name.
    #[staticmethod]
    #[expect(clippy::needless_pass_by_value, reason = "pyo3 extracts arguments as owned values")]
    fn load(path: PathBuf) -> BindResult<Self> {
        let (world, source) =
            sonarq::worlds::resolve_world(&path.display().to_string()).map_err(from_facade)?;
        Ok(Self { inner: Arc::new(world), source })
    }

    /// Parses a world in the native TOML format.
    #[staticmethod]
    #[pyo3(signature = (text, *, source = "<string>"))]
    fn from_toml(text: &str, source: &str) -> BindResult<Self> {
        Ok(Self { inner: Arc::new(World::from_toml_str(text, source)?), source: source.to_owned() })
    }

    /// The names of the worlds shipped with sonarq.
    #[staticmethod]
    fn shipped() -> Vec<&'static str> {
        shipped_names()
    }

    /// The world's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name().to_owned()
    }

    /// Where the world was loaded from.
    #[getter]
    fn source(&self) -> String {
        self.source.clone()
    }

    /// `[x_min, y_min, x_max, y_max]` in metres.
    #[getter]
    fn bounds<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let b = self.inner.bounds();
        PyArray1::from_slice(py, &[b.min_x, b.min_y, b.max_x, b.max_y])
    }

    /// Every obstacle outline as segments `[x1, y1, x2, y2]`, shape (K, 4), metres.
    #[getter]
    fn segments<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyArray2<f64>>> {
        let rows: Vec<Vec<f64>> = self.inner.segments().iter().map(|s| s.to_vec()).collect();
        if rows.is_empty() {
            return Ok(PyArray2::zeros(py, [0, 4], false));
        }
        rows_to_array(py, &rows)
    }

    /// The start pose `(x, y, theta)` (metres, radians), or None.
    #[getter]
    fn start(&self) -> Option<(f64, f64, f64)> {
        self.inner.start().map(|p| (p.x, p.y, p.theta))
    }

    fn __repr__(&self) -> String {
        format!("World({:?}, {} segments)", self.inner.name(), self.inner.segments().len())
    }
}
