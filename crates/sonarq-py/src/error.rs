//! The bridge from every Rust error to a Python exception.

use pyo3::PyErr;
use pyo3::exceptions::{
    PyFileExistsError, PyFileNotFoundError, PyOSError, PyPermissionError, PyRuntimeError, PyTypeError,
    PyValueError,
};
use sonarq::learn::LearnError;
use sonarq::record::RecordError;
use sonarq::sim::SimError;

/// Every failure a binding can report, mapped to one Python exception class.
#[derive(Debug, thiserror::Error)]
pub enum BindError {
    /// An error of the learning core.
    #[error(transparent)]
    Learn(#[from] LearnError),
    /// An error of the simulator (world files included).
    #[error(transparent)]
    Sim(#[from] SimError),
    /// An error of the recorder or the plots.
    #[error(transparent)]
    Record(#[from] RecordError),
    /// An argument with the right type but a bad value (shape, range, name).
    #[error("{0}")]
    Value(String),
    /// An argument of the wrong type.
    #[error("{0}")]
    Type(String),
    /// A call made in the wrong state (e.g. `step` while a failure awaits `recover`).
    #[error("{0}")]
    State(String),
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
}

fn io_error(message: String, kind: std::io::ErrorKind) -> PyErr {
    use std::io::ErrorKind;
    match kind {
        ErrorKind::NotFound => PyFileNotFoundError::new_err(message),
        ErrorKind::PermissionDenied => PyPermissionError::new_err(message),
        ErrorKind::AlreadyExists => PyFileExistsError::new_err(message),
        _ => PyOSError::new_err(message),
    }
}

impl From<BindError> for PyErr {
    fn from(err: BindError) -> Self {
        let message = err.to_string();
        match err {
            BindError::Learn(LearnError::Io { source, .. })
            | BindError::Sim(SimError::Io { source, .. })
            | BindError::Record(RecordError::Io { source, .. })
            | BindError::Io { source, .. } => io_error(message, source.kind()),
            BindError::Sim(SimError::NeedsRecovery) | BindError::State(_) => PyRuntimeError::new_err(message),
            BindError::Learn(_) | BindError::Sim(_) | BindError::Record(_) | BindError::Value(_) => {
                PyValueError::new_err(message)
            }
            BindError::Type(_) => PyTypeError::new_err(message),
        }
    }
}

/// Unwraps the facade's error into the bridge, keeping the underlying error's class.
pub fn from_facade(err: sonarq::Error) -> BindError {
    match err {
        sonarq::Error::Learn(e) => BindError::Learn(e),
        sonarq::Error::Sim(e) => BindError::Sim(e),
        sonarq::Error::Record(e) => BindError::Record(e),
        sonarq::Error::Io { path, source } => BindError::Io { path: path.display().to_string(), source },
        other @ (sonarq::Error::Config { .. } | sonarq::Error::Invalid { .. }) => {
            BindError::Value(other.to_string())
        }
    }
}

/// Shorthand for binding results.
pub type BindResult<T> = Result<T, BindError>;
