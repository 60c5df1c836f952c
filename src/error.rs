//! The facade's error type: every failure of a run, naming its culprit.

use std::path::PathBuf;

/// What can stop a training or evaluation run from starting or finishing.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A config file is malformed (syntax, unknown key, wrong type).
    #[error("{file}:{line}:{column}: {message}")]
    Config {
        /// The config file.
        file: String,
        /// 1-based line (0 when unknown).
        line: usize,
        /// 1-based column (0 when unknown).
        column: usize,
        /// What is wrong.
        message: String,
    },
    /// A run parameter has an invalid value.
    #[error("invalid config: `{field}` {message}")]
    Invalid {
        /// The offending field.
        field: &'static str,
        /// What is wrong with its value.
        message: String,
    },
    /// An error of the learning core.
    #[error(transparent)]
    Learn(#[from] sonarq_learn::LearnError),
    /// An error of the simulator (world files included).
    #[error(transparent)]
    Sim(#[from] sonarq_sim::SimError),
    /// An error of the recorder or the plots.
    #[error(transparent)]
    Record(#[from] sonarq_record::RecordError),
    /// A file or folder could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
}

/// Shorthand for results of the facade.
pub type Result<T, E = Error> = std::result::Result<T, E>;
