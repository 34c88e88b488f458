//! The crate's one error type.

use std::path::PathBuf;

/// Everything that can go wrong while rendering, drawing overlays or writing outputs.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The caller passed something the renderer cannot use (sizes, lengths, ranges).
    #[error("invalid input: {0}")]
    InvalidInput(String),
    /// A wgpu call failed (mapping, polling, validation).
    #[error("GPU: {0}")]
    Gpu(String),
    /// The shipped font could not be parsed.
    #[error("font: {0}")]
    Font(String),
    /// Reading or writing a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// An image encoder (PNG, EXR) failed.
    #[error("{}: encoding {format}: {message}", path.display())]
    Encode {
        /// The file.
        path: PathBuf,
        /// "PNG" or "EXR".
        format: &'static str,
        /// The encoder's message.
        message: String,
    },
}

/// The crate's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;
