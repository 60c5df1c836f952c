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
    /// A size that allocates (clusters, inputs, actions, grid cells, tilings, tiles, features)
    /// exceeds its limit (the `MAX_*` constants of the `limits` module, e.g.
    /// [`MAX_CLUSTERS`](crate::MAX_CLUSTERS)).
    #[error("`{field}` = {value} exceeds the limit of {limit} ({need})")]
    TooLarge {
        /// The offending field (`agent.n_clusters`, `grid.bins`, ...) or derived size.
        field: &'static str,
        /// The value asked for.
        value: usize,
        /// The largest value allowed (given the other sizes, where it depends on them).
        limit: usize,
        /// What the value would need (memory, cells), and what the limit depends on.
        need: String,
    },
    /// Sizes each within their own limits whose tables together exceed the memory budget of one
    /// learner ([`MAX_TABLE_BYTES`](crate::MAX_TABLE_BYTES)).
    #[error(
        "{what} ({sizes}) would need {}, over the budget of {} per learner",
        sonarq_io::format_bytes(*.need_bytes),
        sonarq_io::format_bytes(*.budget_bytes)
    )]
    OverBudget {
        /// Whose tables (`the kohonen learner's tables`, `a Q-table`).
        what: &'static str,
        /// The sizes that multiply up, with their fields.
        sizes: String,
        /// The bytes the tables would need (saturating at `u64::MAX`).
        need_bytes: u64,
        /// The budget, in bytes.
        budget_bytes: u64,
    },
    /// A checkpoint file holds invalid data: not UTF-8, not JSON, a wrong header, a missing or
    /// unknown field, a size over its limit, a shape that disagrees with its config. Not an I/O
    /// failure: the file was read, its contents are wrong.
    #[error("invalid checkpoint {path}: {reason}")]
    InvalidCheckpoint {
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
    /// Reading or writing a file failed (missing, unreadable, not a regular file, over the size
    /// limit of its kind).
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
