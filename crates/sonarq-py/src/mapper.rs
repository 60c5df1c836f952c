//! `sonarq.Mapper`: the sonar occupancy-grid mapper of `train --map`, fed from an `Env`.

use std::path::{Path, PathBuf};

use numpy::PyArray2;
use numpy::ndarray::Array2;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sonarq::map::{MapConfig, Mapper};
use sonarq::mapping::{sonar_beams, world_bounds, world_metrics};

use crate::arrays::vector;
use crate::config::table_config;
use crate::env::PyEnv;
use crate::error::{BindError, BindResult, from_facade};
use crate::world::world_arg;

/// A log-odds occupancy grid built from an `Env`'s sonar readings.
#[pyclass(name = "Mapper", module = "sonarq._sonarq")]
pub struct PyMapper {
    inner: Mapper,
}

/// `[map]` keys from keywords, through the one config schema (errors name `map.<key>`).
fn map_config(keywords: Option<&Bound<'_, PyDict>>) -> BindResult<MapConfig> {
    let config = table_config("map", keywords)?.map;
    if !config.odometry.is_zero() {
        return Err(BindError::Value(
            "`map.odometry`: a Mapper maps at the pose it is given; pass update(env, pose=...) with your \
             own dead-reckoned pose, or train(map={...}) for the run's odometry noise"
                .into(),
        ));
    }
    Ok(config)
}

/// The map's area: a world's bounds, or `[x_min, y_min, x_max, y_max]` in metres.
fn bounds_arg(area: &Bound<'_, PyAny>) -> BindResult<[f64; 4]> {
    if let Ok(b) = vector(area, "world_or_bounds", 4) {
        return Ok([b[0], b[1], b[2], b[3]]);
    }
    Ok(world_bounds(&world_arg(area)?.world))
}

/// A path argument (`str` or `os.PathLike`).
fn path_arg(path: &Bound<'_, PyAny>) -> BindResult<PathBuf> {
    path.extract().map_err(|_| BindError::Type("`path` must be a str or an os.PathLike".into()))
}

/// `path` as the folder and stem of a ROS map pair: `maps/office` or `maps/office.yaml`.
fn split_map_path(path: &Path) -> BindResult<(PathBuf, String)> {
    let named_yaml = path.extension().is_some_and(|e| e == "yaml" || e == "yml");
    let stem = if named_yaml { path.file_stem() } else { path.file_name() };
    let stem = stem
        .and_then(|s| s.to_str())
        .ok_or_else(|| BindError::Value(format!("`path` {} names no file", path.display())))?;
    let dir = path.parent().map_or_else(PathBuf::new, Path::to_path_buf);
    let dir = if dir.as_os_str().is_empty() { PathBuf::from(".") } else { dir };
    Ok((dir, stem.to_owned()))
}

#[pymethods]
impl PyMapper {
    /// `Mapper(world_or_bounds, **keys)`: an empty map (every cell unknown) of a world (a
    /// `World`, path or shipped name: its bounds) or of `[x_min, y_min, x_max, y_max]`, plus
    /// `margin_m` on every side; keywords are the `[map]` table's keys (`resolution_m=0.1`).
    #[new]
    #[pyo3(signature = (world_or_bounds, **keywords))]
    fn new(world_or_bounds: &Bound<'_, PyAny>, keywords: Option<&Bound<'_, PyDict>>) -> BindResult<Self> {
        let bounds = bounds_arg(world_or_bounds)?;
        Ok(Self { inner: Mapper::new(map_config(keywords)?, bounds)? })
    }

    /// Adds `env`'s latest readings, taken at its pose (or at `pose = (x, y, theta)`, e.g. a
    /// dead-reckoned one), with its sonar ring's cones.
    #[pyo3(signature = (env, *, pose = None))]
    fn update(&mut self, env: &Bound<'_, PyEnv>, pose: Option<(f64, f64, f64)>) -> BindResult<()> {
        let env = &env.borrow().inner;
        let p = env.pose();
        let (x, y, theta) = pose.unwrap_or((p.x, p.y, p.theta));
        Ok(self.inner.update([x, y, theta], &sonar_beams(env), env.readings())?)
    }

    /// The map as a fresh float32 array of shape `(height, width)`, row 0 the bottom row
    /// (smallest y; `imshow(..., origin="lower")`): occupancy probabilities in [0, 1] (0.5
    /// unknown), or the natural log-odds with `log_odds=True`.
    #[pyo3(signature = (*, log_odds = false))]
    fn to_numpy<'py>(&self, py: Python<'py>, log_odds: bool) -> BindResult<Bound<'py, PyArray2<f32>>> {
        let grid = self.inner.grid();
        let cells = if log_odds { self.inner.log_odds().to_vec() } else { self.inner.probabilities() };
        let array = Array2::from_shape_vec((grid.height(), grid.width()), cells)
            .map_err(|e| BindError::State(e.to_string()))?;
        Ok(PyArray2::from_owned_array(py, array))
    }

    /// Writes `<stem>.pgm` and `<stem>.yaml` as ROS `map_saver` does (`path` is `dir/stem` or
    /// `dir/stem.yaml`); the two paths. `World.load` reads the YAML back as a world.
    fn save(&self, path: &Bound<'_, PyAny>) -> BindResult<(PathBuf, PathBuf)> {
        let (dir, stem) = split_map_path(&path_arg(path)?)?;
        let files = self.inner.write_ros_map(&dir, &stem)?;
        Ok((files.yaml, files.pgm))
    }

    /// Writes the map as a PNG at `path`, with `world`'s true walls drawn over it when given.
    #[pyo3(signature = (path, *, world = None))]
    fn save_png(&self, path: &Bound<'_, PyAny>, world: Option<&Bound<'_, PyAny>>) -> BindResult<()> {
        let path = path_arg(path)?;
        let world = world.map(world_arg).transpose()?;
        let walls = world.as_ref().map_or(&[][..], |w| w.world.segments());
        Ok(self.inner.write_png(&path, walls)?)
    }

    /// The map scored against `world`'s true geometry, as `summary.json`'s `map` has it:
    /// `occupied_precision`, `occupied_recall`, `explored_free_fraction` (None when undefined)
    /// and the cell counts behind them.
    fn metrics(&self, py: Python<'_>, world: &Bound<'_, PyAny>) -> BindResult<Py<PyAny>> {
        let world = world_arg(world)?;
        let metrics = world_metrics(&self.inner, &world.world).map_err(from_facade)?;
        pythonize::pythonize(py, &metrics).map(Bound::unbind).map_err(|e| BindError::State(e.to_string()))
    }

    /// Forgets everything: every cell back to unknown.
    fn clear(&mut self) {
        self.inner.clear();
    }

    /// Cell side, metres.
    #[getter]
    fn resolution_m(&self) -> f64 {
        self.inner.grid().resolution_m()
    }

    /// The lower-left corner `(x, y)` of cell (0, 0), metres.
    #[getter]
    fn origin(&self) -> (f64, f64) {
        let [x, y] = self.inner.grid().origin();
        (x, y)
    }

    /// `(height, width)` in cells: the shape of `to_numpy()`.
    #[getter]
    fn shape(&self) -> (usize, usize) {
        (self.inner.grid().height(), self.inner.grid().width())
    }

    /// How many updates were applied.
    #[getter]
    fn updates(&self) -> u64 {
        self.inner.updates()
    }

    fn __repr__(&self) -> String {
        let g = self.inner.grid();
        format!(
            "Mapper({} x {} cells of {} m, {} updates)",
            g.width(),
            g.height(),
            g.resolution_m(),
            self.inner.updates()
        )
    }
}
