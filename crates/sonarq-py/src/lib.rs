//! Python bindings of sonarq, built by maturin into the `sonarq` package as `sonarq._sonarq`.
//!
//! Modules: [`agent`] (`Agent`), [`coding`] (`coarse_code`), [`arrays`] (NumPy conversions),
//! [`json`] (summaries and configs as dicts), [`error`] (the one Rust → Python error bridge).

use pyo3::prelude::*;

pub mod agent;
pub mod arrays;
pub mod coding;
pub mod error;
pub mod json;

/// The native module.
#[pymodule]
fn _sonarq(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", sonarq::VERSION)?;
    m.add_class::<agent::PyAgent>()?;
    m.add_function(wrap_pyfunction!(coding::coarse_code, m)?)?;
    Ok(())
}
