//! The bridge from every Rust error to a Python exception.

use pyo3::PyErr;
use pyo3::exceptions::{
    PyBlockingIOError, PyFileExistsError, PyFileNotFoundError, PyIsADirectoryError, PyOSError,
    PyPermissionError, PyRuntimeError, PyTypeError, PyValueError,
};
use sonarq::config::KeyProblem;
use sonarq::learn::LearnError;
use sonarq::map::MapError;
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
    /// An error of the mapper or of writing a map.
    #[error(transparent)]
    Map(#[from] MapError),
    /// An argument with the right type but a bad value (shape, range, name).
    #[error("{0}")]
    Value(String),
    /// An argument of the wrong type.
    #[error("{0}")]
    Type(String),
    /// A call made in the wrong state (e.g. `step` while a failure awaits `recover`).
    #[error("{0}")]
    State(String),
    /// A Python exception raised on the way (e.g. a warning turned into an error), passed on.
    #[error("{0}")]
    Python(PyErr),
    /// An OS-level failure whose message already names its culprit.
    #[error("{0}")]
    Os(std::io::Error),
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
        ErrorKind::IsADirectory => PyIsADirectoryError::new_err(message),
        ErrorKind::WouldBlock => PyBlockingIOError::new_err(message),
        // What Python's own text and JSON readers raise for bytes that are not what they expect.
        ErrorKind::InvalidData => PyValueError::new_err(message),
        _ => PyOSError::new_err(message),
    }
}

impl From<BindError> for PyErr {
    fn from(err: BindError) -> Self {
        let message = err.to_string();
        match err {
            BindError::Learn(LearnError::Io { source, .. })
            | BindError::Sim(SimError::Io { source, .. })
            | BindError::Record(RecordError::Io { source, .. } | RecordError::LiveBind { source, .. })
            | BindError::Map(MapError::Io { source, .. })
            | BindError::Io { source, .. }
            | BindError::Os(source) => io_error(message, source.kind()),
            BindError::Sim(SimError::NeedsRecovery) | BindError::State(_) => PyRuntimeError::new_err(message),
            BindError::Learn(_)
            | BindError::Sim(_)
            | BindError::Record(_)
            | BindError::Map(_)
            | BindError::Value(_) => PyValueError::new_err(message),
            BindError::Type(_) => PyTypeError::new_err(message),
            BindError::Python(err) => err,
        }
    }
}

/// Unwraps the facade's error into the bridge, keeping the underlying error's class: an unknown
/// key or a value of the wrong type is a `TypeError` (as an unexpected keyword argument is), a
/// bad value a `ValueError`, a missing world or a used run folder an `OSError` subclass.
pub fn from_facade(err: sonarq::Error) -> BindError {
    match err {
        sonarq::Error::Learn(e) => BindError::Learn(e),
        sonarq::Error::Sim(e) => BindError::Sim(e),
        sonarq::Error::Record(e) => BindError::Record(e),
        sonarq::Error::Map(e) => BindError::Map(e),
        sonarq::Error::Io { path, source } => BindError::Io { path: path.display().to_string(), source },
        sonarq::Error::Key { problem: KeyProblem::Unknown | KeyProblem::Type, .. } => {
            BindError::Type(err.to_string())
        }
        sonarq::Error::UnknownWorld { .. } => {
            BindError::Os(std::io::Error::new(std::io::ErrorKind::NotFound, err.to_string()))
        }
        sonarq::Error::OutDirInUse { .. } => {
            BindError::Os(std::io::Error::new(std::io::ErrorKind::AlreadyExists, err.to_string()))
        }
        other
        @ (sonarq::Error::Config { .. } | sonarq::Error::Invalid { .. } | sonarq::Error::Key { .. }) => {
            BindError::Value(other.to_string())
        }
    }
}

/// Shorthand for binding results.
pub type BindResult<T> = Result<T, BindError>;
