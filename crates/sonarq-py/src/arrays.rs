//! NumPy conversions: checked array-likes in, fresh arrays out.

use numpy::{AllowTypeChange, PyArray2, PyArrayLikeDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::error::{BindError, BindResult};

/// Reads `obj` as a 1-D float vector of length `len` (any real dtype, lists too).
pub fn vector(obj: &Bound<'_, PyAny>, name: &str, len: usize) -> BindResult<Vec<f64>> {
    let array = float_array(obj, name)?;
    if array.ndim() != 1 || array.len() != len {
        return Err(BindError::Value(format!("`{name}` must have shape ({len},), got {:?}", array.shape())));
    }
    Ok(array.as_array().iter().copied().collect())
}

/// Reads `obj` as a 2-D float matrix of shape `(rows, cols)`, returned as rows.
pub fn matrix(obj: &Bound<'_, PyAny>, name: &str, rows: usize, cols: usize) -> BindResult<Vec<Vec<f64>>> {
    let array = float_array(obj, name)?;
    if array.shape() != [rows, cols] {
        return Err(BindError::Value(format!(
            "`{name}` must have shape ({rows}, {cols}), got {:?}",
            array.shape()
        )));
    }
    Ok(array.as_array().rows().into_iter().map(|r| r.iter().copied().collect()).collect())
}

/// Reads `obj` as an N-D float array of any shape.
pub fn float_array<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
) -> BindResult<PyArrayLikeDyn<'py, f64, AllowTypeChange>> {
    obj.extract::<PyArrayLikeDyn<'py, f64, AllowTypeChange>>().map_err(|_| {
        let type_name = obj.get_type().name().map_or_else(|_| "?".to_owned(), |n| n.to_string());
        BindError::Type(format!("`{name}` must be an array of real numbers, got {type_name}"))
    })
}

/// Rows of equal length as a fresh 2-D float64 array.
pub fn rows_to_array<'py>(py: Python<'py>, rows: &[Vec<f64>]) -> BindResult<Bound<'py, PyArray2<f64>>> {
    PyArray2::from_vec2(py, rows).map_err(|e| BindError::Value(e.to_string()))
}
