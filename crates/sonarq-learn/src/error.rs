//! The one error type of the learning crate.

use std::path::PathBuf;

/// Everything that can go wrong in `sonarq-learn`; each variant names the culprit.
#[derive(Debug, thiserror::Error)]
pub enum LearnError {
    /// A configuration field holds a value outside its valid range.
    #[error("invalid config: `{field}` = {value} ({reason})")]
    InvalidConfig {
        /// The offending field.
        field: &'static str,
        /// The rejected value, as text.
        value: String,
        /// What the field must satisfy.
        reason: &'static str,
    },
    /// An input vector has the wrong number of elements.
    #[error("input has {got} elements, expected {expected}")]
    InputLength {
        /// The agent's number of inputs L.
        expected: usize,
        /// The length that was passed.
        got: usize,
    },
    /// An input element is NaN or infinite.
    #[error("input element {index} is {value}, expected a finite number")]
    NonFiniteInput {
        /// Index of the element.
        index: usize,
        /// The value found.
        value: f64,
    },
    /// A matrix has the wrong shape.
    #[error("`{what}` has shape {got:?}, expected {expected:?}")]
    Shape {
        /// Which matrix.
        what: &'static str,
        /// Expected (rows, columns).
        expected: (usize, usize),
        /// Shape found (rows, columns).
        got: (usize, usize),
    },
    /// A matrix holds a NaN or infinite entry.
    #[error("`{what}`[{row}][{col}] is {value}, expected a finite number")]
    NonFiniteEntry {
        /// Which matrix.
        what: &'static str,
        /// Row of the entry.
        row: usize,
        /// Column of the entry.
        col: usize,
        /// The value found.
        value: f64,
    },
    /// A value outside the valid range for its role (e.g. a trace outside [0, 1]).
    #[error("`{what}` = {value} is out of range ({reason})")]
    OutOfRange {
        /// What the value is.
        what: &'static str,
        /// The value, as text.
        value: String,
        /// The valid range.
        reason: &'static str,
    },
    /// A checkpoint file is not a valid checkpoint.
    #[error("checkpoint {path}: {reason}")]
    Checkpoint {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// A checkpoint was written by an unsupported format version.
    #[error(
        "checkpoint {path}: format version {found} is not supported (this build reads version {supported})"
    )]
    CheckpointVersion {
        /// The file.
        path: PathBuf,
        /// The version in the file.
        found: u64,
        /// The version this build reads and writes.
        supported: u64,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
}

/// Shorthand for results of this crate.
pub type Result<T, E = LearnError> = std::result::Result<T, E>;
