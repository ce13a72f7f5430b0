//! The library's error type: every failure names the file (when there is one) and the problem.

use std::path::{Path, PathBuf};

/// Everything that can go wrong between a scene file and an image.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A scene, buffer or image file that could not be read or parsed.
    #[error("{path}: {message}")]
    File { path: PathBuf, message: String },
    /// A request that makes no sense regardless of any file (absurd size, bad option).
    #[error("{0}")]
    Invalid(String),
    /// Writing an image failed.
    #[error("{path}: cannot write: {message}")]
    Output { path: PathBuf, message: String },
}

impl Error {
    /// An error about `path`.
    pub fn file(path: impl AsRef<Path>, message: impl Into<String>) -> Self {
        Error::File {
            path: path.as_ref().to_path_buf(),
            message: message.into(),
        }
    }

    /// An error that concerns no file.
    pub fn invalid(message: impl Into<String>) -> Self {
        Error::Invalid(message.into())
    }
}

/// The library's result type.
pub type Result<T> = std::result::Result<T, Error>;
