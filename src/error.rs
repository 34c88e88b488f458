//! The crate's one error type: every failure names the file, the record and what was expected.

use std::path::PathBuf;

/// Errors of the georay library.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The file could not be opened, read or written. The OS error is part of the message (not a
    /// separate `source`), so error chains print it once.
    #[error("{path}: {cause}")]
    Io { path: PathBuf, cause: std::io::Error },
    /// The file's content is malformed: truncated, corrupt or out of range.
    #[error("{path}{}: {message}", record.map(|r| format!(" (record {r})")).unwrap_or_default())]
    Format {
        path: PathBuf,
        /// Zero-based record (point, line, pose) where the problem was found, when there is one.
        record: Option<u64>,
        message: String,
    },
    /// The file is well-formed but uses something georay does not support.
    #[error("{path}: unsupported: {message}")]
    Unsupported { path: PathBuf, message: String },
    /// An output cannot or must not be written (a folder, not writable, one of the inputs).
    #[error("output {path} {message}")]
    Output { path: PathBuf, message: String },
    /// A project or configuration value is wrong.
    #[error("{path}: {message}")]
    Config { path: PathBuf, message: String },
    /// A time query fell outside the trajectory's span.
    #[error("time {time_s:.6} s is outside the trajectory span [{start_s:.6}, {end_s:.6}] s")]
    TimeOutOfRange { time_s: f64, start_s: f64, end_s: f64 },
    /// Geometry too degenerate to give an answer (parallel rays, too few points...).
    #[error("degenerate geometry: {0}")]
    Degenerate(String),
    /// An argument is invalid (NaN, empty, wrong size).
    #[error("invalid input: {0}")]
    InvalidInput(String),
    /// No GPU adapter; the message says what to install.
    #[error("no GPU adapter found: {0}")]
    NoAdapter(String),
    /// The shipped font could not be parsed (a broken build, not bad input).
    #[error("font: {0}")]
    Font(String),
    /// A GPU operation failed.
    #[error("GPU error: {0}")]
    Gpu(String),
    /// A chart could not be drawn (the plotting crate refused it; not bad input).
    #[error("chart: {0}")]
    Chart(String),
}

/// Result with the crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, cause: std::io::Error) -> Self {
        Self::Io { path: path.into(), cause }
    }

    /// A format error on `path` at an optional record.
    pub fn format(path: impl Into<PathBuf>, record: Option<u64>, message: impl Into<String>) -> Self {
        Self::Format { path: path.into(), record, message: message.into() }
    }
}
