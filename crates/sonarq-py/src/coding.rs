//! `sonarq.coarse_code`: eq. 12 over NumPy arrays.

use numpy::{IntoPyArray, PyArrayDyn};
use pyo3::prelude::*;
use sonarq::learn::CoarseCoder;

use crate::arrays::float_array;
use crate::error::BindResult;

/// Codes sonar ranges (metres, any shape) into [-1, 1]; NaN or infinite ranges raise `ValueError`.
#[pyfunction]
#[pyo3(signature = (ranges, range_min = 0.15, range_max = 2.5))]
pub fn coarse_code<'py>(
    py: Python<'py>,
    ranges: &Bound<'py, PyAny>,
    range_min: f64,
    range_max: f64,
) -> BindResult<Bound<'py, PyArrayDyn<f64>>> {
    let coder = CoarseCoder::new(range_min, range_max)?;
    let array = float_array(ranges, "ranges")?;
    let view = array.as_array();
    let mut coded = view.to_owned();
    for (i, v) in coded.iter_mut().enumerate() {
        *v = coder.code_one(i, *v)?;
    }
    Ok(coded.into_pyarray(py))
}
