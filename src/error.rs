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
    #[error("invalid config: `{field}` = {value}: {reason}")]
    Invalid {
        /// The offending key, dotted (`agent.n_clusters`).
        field: String,
        /// Its value, as text.
        value: String,
        /// What it must be.
        reason: String,
    },
    /// A key set by a flag, a keyword or a preset is unknown, or its value has the wrong type.
    #[error("{origin}: `{key}`: {message}")]
    Key {
        /// Where the key was set (`--set`, `--clusters`, `keyword`, `preset wander`, ...).
        origin: String,
        /// The dotted key.
        key: String,
        /// Whether the key is unknown, or its value has the wrong type or an invalid value.
        problem: KeyProblem,
        /// What is wrong.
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
    /// An error of the mapper (`[map]`) or of writing the map's files.
    #[error(transparent)]
    Map(#[from] sonarq_map::MapError),
    /// A world argument is neither a file nor a shipped world's name.
    #[error(
        "unknown world {spec:?}: no such file, and not a shipped world ({shipped}); world files have one of the extensions {extensions}; generated worlds are gen:<kind>:<seed>[:key=value...] (kinds: {kinds})"
    )]
    UnknownWorld {
        /// The argument as given.
        spec: String,
        /// The shipped worlds' names.
        shipped: String,
        /// The supported file extensions.
        extensions: String,
        /// The kinds of generated worlds.
        kinds: String,
    },
    /// An output folder holds files already.
    #[error("{}: the output folder is not empty ({found}): {hint}", path.display())]
    OutDirInUse {
        /// The folder.
        path: PathBuf,
        /// What it holds.
        found: String,
        /// What to do about it.
        hint: &'static str,
    },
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

impl Error {
    /// An [`Error::Invalid`] for `field` (a dotted key) with `value` and the `reason` it is rejected.
    pub fn invalid(field: &str, value: impl std::fmt::Display, reason: impl Into<String>) -> Self {
        Self::Invalid { field: field.to_owned(), value: value.to_string(), reason: reason.into() }
    }
}

/// What is wrong with a key set by a layer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KeyProblem {
    /// No such key.
    Unknown,
    /// The value has the wrong type.
    Type,
    /// The value has the right type but is not allowed (e.g. an unknown enum name).
    Value,
}

/// Shorthand for results of the facade.
pub type Result<T, E = Error> = std::result::Result<T, E>;
