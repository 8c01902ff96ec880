//! The one error type of the library: every failure a user can cause ends here, never in a panic.

use std::path::PathBuf;

/// Everything that can go wrong while loading a scene or rendering it.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file concerned.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// A file was read but its contents are wrong (`line` when the parser knows it).
    #[error("{path}{}: {message}", line.map(|l| format!(":{l}")).unwrap_or_default())]
    Parse {
        /// The file concerned.
        path: PathBuf,
        /// 1-based line number, when known.
        line: Option<usize>,
        /// What is wrong.
        message: String,
    },
    /// A scene or mesh that cannot be rendered (NaN coordinates, no triangles, bad parameters).
    #[error("invalid scene: {0}")]
    InvalidScene(String),
    /// An image size of zero or above the documented limit; refused before allocating.
    #[error("invalid image size {width}x{height}: {reason}")]
    InvalidSize {
        /// Requested width in pixels.
        width: u32,
        /// Requested height in pixels.
        height: u32,
        /// Why it was refused.
        reason: String,
    },
    /// Encoding an image failed.
    #[error("encoding {path}: {message}")]
    Encode {
        /// The file concerned.
        path: PathBuf,
        /// What the encoder said.
        message: String,
    },
}

/// Shorthand for results whose error is [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
