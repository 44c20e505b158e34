//! The crate's error type.

use std::path::PathBuf;

use thiserror::Error;

/// Errors of the learners.
#[derive(Debug, Error)]
pub enum AlgoError {
    /// A tensor operation failed.
    #[error("tensor op: {0}")]
    Candle(#[from] candle_core::Error),
    /// The env failed.
    #[error("env: {0}")]
    Env(#[from] interplay_core::env::EnvError),
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A checkpoint is malformed or does not match the model.
    #[error("checkpoint {path}: {msg}")]
    Checkpoint {
        /// The checkpoint file.
        path: PathBuf,
        /// What is wrong (names the tensor or metadata key).
        msg: String,
    },
    /// An invalid configuration value (names the key).
    #[error("config key `{key}`: {msg}")]
    Config {
        /// Dotted key path.
        key: &'static str,
        /// What is wrong.
        msg: String,
    },
    /// The env and the config disagree (dimensions, agent counts).
    #[error("env/config mismatch: {0}")]
    Mismatch(String),
    /// A NaN or infinite value appeared in training.
    #[error("non-finite value: {0}")]
    NonFinite(String),
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, AlgoError>;
