//! The crate's one error type.

use std::path::PathBuf;

/// Everything that can go wrong while building, measuring or writing a map.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MapError {
    /// A configuration field is out of range.
    #[error("invalid configuration: {field} = {value}: {reason}")]
    Config {
        /// Dotted path of the field, e.g. `map.resolution_m`.
        field: &'static str,
        /// The offending value, as text.
        value: String,
        /// What it must be, with the limit.
        reason: String,
    },
    /// The map's bounds are not a finite, non-empty rectangle.
    #[error("invalid map bounds [{min_x}, {min_y}, {max_x}, {max_y}]: {reason}")]
    Bounds {
        /// Smallest x in metres.
        min_x: f64,
        /// Smallest y in metres.
        min_y: f64,
        /// Largest x in metres.
        max_x: f64,
        /// Largest y in metres.
        max_y: f64,
        /// What is wrong with them.
        reason: &'static str,
    },
    /// The grid would have more cells than [`crate::MAX_CELLS`].
    #[error(
        "the map grid would be {width} x {height} = {cells} cells, over the limit of {limit} \
         cells: coarsen map.resolution_m ({resolution_m} m) or map a smaller area"
    )]
    GridTooLarge {
        /// Cells along x (saturated on overflow).
        width: u64,
        /// Cells along y (saturated on overflow).
        height: u64,
        /// `width × height` (saturated on overflow).
        cells: u64,
        /// [`crate::MAX_CELLS`].
        limit: u64,
        /// The cell size asked for, in metres.
        resolution_m: f64,
    },
    /// An input value is unusable (a slice of the wrong length, a non-finite segment, a bad
    /// file stem, thresholds out of order).
    #[error("invalid {field}: {reason}")]
    Input {
        /// The input, e.g. `readings` or `segments[3]`.
        field: String,
        /// What is wrong with it.
        reason: String,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {source}", path = .path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the OS said.
        #[source]
        source: std::io::Error,
    },
    /// Encoding an image failed.
    #[error("encoding {path}: {source}", path = .path.display())]
    Image {
        /// The image being encoded.
        path: PathBuf,
        /// The encoder's error.
        #[source]
        source: image::ImageError,
    },
}

/// `Result` with [`MapError`].
pub type Result<T, E = MapError> = std::result::Result<T, E>;

impl MapError {
    pub(crate) fn config(field: &'static str, value: f64, reason: impl Into<String>) -> Self {
        Self::Config { field, value: value.to_string(), reason: reason.into() }
    }

    pub(crate) fn input(field: impl Into<String>, reason: impl Into<String>) -> Self {
        Self::Input { field: field.into(), reason: reason.into() }
    }

    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io { path: path.into(), source }
    }
}

/// An error for `field` = `value` unless `value` is finite and `ok`.
pub(crate) fn check(field: &'static str, value: f64, ok: bool, reason: impl Into<String>) -> Result<()> {
    if ok && value.is_finite() { Ok(()) } else { Err(MapError::config(field, value, reason)) }
}
