//! The crate's error type: every variant names the file (or clip) and the key involved.

use std::path::PathBuf;

/// Errors of `interplay-human`.
#[derive(Debug, thiserror::Error)]
pub enum HumanError {
    /// The file could not be opened, read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The file is not a readable npz archive or an entry is not a readable npy array.
    #[error("{path}: not a readable npz archive: {message}")]
    Npz {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// A required key is absent.
    #[error("{path}: missing key `{key}`")]
    MissingKey {
        /// The file.
        path: PathBuf,
        /// The missing key.
        key: String,
    },
    /// An array has the wrong shape or an unreadable dtype.
    #[error("{path}: key `{key}`: {message}")]
    BadArray {
        /// The file.
        path: PathBuf,
        /// The key.
        key: String,
        /// What is wrong (expected vs. found).
        message: String,
    },
    /// An array holds NaN or infinity.
    #[error("{path}: key `{key}`: non-finite value {value} at flat element {index}")]
    NonFinite {
        /// The file.
        path: PathBuf,
        /// The key.
        key: String,
        /// Flat (row-major) index of the first bad element.
        index: usize,
        /// The bad value.
        value: f64,
    },
    /// A value is outside its valid domain (bad argument, inconsistent data).
    #[error("{context}: {message}")]
    Invalid {
        /// Where: a file and key, a clip name or a function argument.
        context: String,
        /// What is wrong.
        message: String,
    },
}

impl HumanError {
    /// Shorthand for [`HumanError::Invalid`].
    pub fn invalid(context: impl Into<String>, message: impl Into<String>) -> Self {
        HumanError::Invalid {
            context: context.into(),
            message: message.into(),
        }
    }
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, HumanError>;
