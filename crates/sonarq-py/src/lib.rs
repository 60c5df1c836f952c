//! Python bindings of sonarq, built by maturin into the `sonarq` package as `sonarq._sonarq`.
//!
//! Modules: [`agent`] (`Agent`), [`coding`] (`coarse_code`), [`world`] (`World`), [`env`](mod@env)
//! (`Env`), [`vec_env`] (`VecEnv`), [`multi_env`] (`MultiEnv`), [`snapshot`] (what `pickle` carries), [`mapper`] (`Mapper`), [`goal`] (`GoalTask`),
//! [`train`] (`train`, `config`), [`config`] (keywords → the one config schema), [`arrays`]
//! (NumPy conversions), [`error`] (the one Rust → Python error bridge).

use pyo3::prelude::*;

pub mod agent;
pub mod arrays;
pub mod coding;
pub mod config;
pub mod env;
pub mod error;
pub mod goal;
pub mod mapper;
pub mod multi_env;
pub mod snapshot;
pub mod train;
pub mod vec_env;
pub mod world;

/// The native module.
#[pymodule]
fn _sonarq(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", sonarq::VERSION)?;
    m.add_class::<agent::PyAgent>()?;
    m.add_class::<world::PyWorld>()?;
    m.add_class::<env::PyEnv>()?;
    m.add_class::<vec_env::PyVecEnv>()?;
    m.add_class::<multi_env::PyMultiEnv>()?;
    m.add_class::<mapper::PyMapper>()?;
    m.add_class::<goal::PyGoalTask>()?;
    m.add_function(wrap_pyfunction!(coding::coarse_code, m)?)?;
    m.add_function(wrap_pyfunction!(train::train, m)?)?;
    m.add_function(wrap_pyfunction!(train::evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(train::config, m)?)?;
    m.add_function(wrap_pyfunction!(train::cli, m)?)?;
    Ok(())
}
