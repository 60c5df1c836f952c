//! The crate's one error type.

use std::path::PathBuf;

/// Everything that can go wrong while recording a run or drawing its figures.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RecordError {
    /// Reading or writing a file failed.
    #[error("{path}: {source}", path = .path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the OS said.
        #[source]
        source: std::io::Error,
    },
    /// The MCAP writer (or reader) failed; its I/O errors are in here too.
    #[error("MCAP: {0}")]
    Mcap(#[from] mcap::McapError),
    /// A message could not be encoded as JSON.
    #[error("JSON encoding: {0}")]
    Json(#[from] serde_json::Error),
    /// A Foxglove message could not be encoded as protobuf.
    #[error("protobuf encoding: {0}")]
    Protobuf(#[from] prost::EncodeError),
    /// A configuration field is out of range.
    #[error("invalid {field} = {value}: {reason}")]
    InvalidConfig {
        /// The field, e.g. `RecordConfig::actions_per_second`.
        field: &'static str,
        /// Its value as given.
        value: String,
        /// What it must be.
        reason: &'static str,
    },
    /// An input value cannot be recorded (non-finite geometry, a slice of the wrong length, a
    /// metrics row that is not a JSON object or changes its fields).
    #[error("invalid {field}: {reason}")]
    InvalidInput {
        /// The input, e.g. `StepRecord::ray_ranges[3]`.
        field: String,
        /// What is wrong with it.
        reason: String,
    },
    /// Drawing a figure failed.
    #[error("plotting {path}: {message}", path = .path.display())]
    Plot {
        /// The figure being drawn.
        path: PathBuf,
        /// plotters' description of the failure.
        message: String,
    },
    /// Encoding a figure as PNG failed.
    #[error("encoding {path}: {source}", path = .path.display())]
    Image {
        /// The figure being encoded.
        path: PathBuf,
        /// The encoder's error.
        #[source]
        source: image::ImageError,
    },
    /// The live view could not listen on its address and port (the port is taken, or the
    /// address is not one of this machine's).
    #[error(
        "live view: cannot listen on {address}: {source} (another live view or Foxglove server \
         running? set live.port to a free port, or 0 to pick one)"
    )]
    LiveBind {
        /// `host:port` as configured.
        address: String,
        /// What the OS said.
        #[source]
        source: std::io::Error,
    },
    /// The live view's runtime thread could not be started.
    #[error("live view: cannot start its server thread: {0}")]
    LiveRuntime(#[source] std::io::Error),
    /// The Foxglove SDK's server refused a channel or failed otherwise.
    #[error("live view: {0}")]
    Live(#[source] foxglove::FoxgloveError),
    /// The bundled font could not be loaded (a build problem, not a user one).
    #[error("the bundled DejaVu Sans font could not be registered with plotters")]
    Font,
}

/// `Result` with [`RecordError`].
pub type Result<T, E = RecordError> = std::result::Result<T, E>;

impl RecordError {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io { path: path.into(), source }
    }

    pub(crate) fn input(field: impl Into<String>, reason: impl Into<String>) -> Self {
        Self::InvalidInput { field: field.into(), reason: reason.into() }
    }
}
