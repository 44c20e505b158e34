//! Errors of the environment crate.

use thiserror::Error;

/// Everything that can go wrong when building or driving an interaction env.
#[derive(Debug, Error)]
pub enum EnvsError {
    /// A config value is invalid; `key` is the dotted path (e.g. `rewards.hug.sigma_iw`).
    #[error("{key}: {message}")]
    Config {
        /// Dotted key path.
        key: String,
        /// What is wrong.
        message: String,
    },
    /// A reference clip is malformed (wrong lengths, non-finite values, ...).
    #[error("reference `{clip}`: {message}")]
    Reference {
        /// Clip name.
        clip: String,
        /// What is wrong.
        message: String,
    },
    /// The physics backend failed.
    #[error("physics: {0}")]
    Sim(#[from] interplay_sim::SimError),
    /// The robot model or config failed.
    #[error("robot: {0}")]
    Robot(#[from] interplay_robot::RobotError),
}

impl EnvsError {
    /// A config error at `key`.
    pub fn config(key: impl Into<String>, message: impl Into<String>) -> Self {
        EnvsError::Config {
            key: key.into(),
            message: message.into(),
        }
    }
    /// A reference-clip error.
    pub fn reference(clip: impl Into<String>, message: impl Into<String>) -> Self {
        EnvsError::Reference {
            clip: clip.into(),
            message: message.into(),
        }
    }
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, EnvsError>;
