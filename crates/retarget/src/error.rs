//! The crate's error type.

use std::path::PathBuf;

/// Errors of `interplay-retarget`.
#[derive(Debug, thiserror::Error)]
pub enum RetargetError {
    /// An error from the robot crate (model, config, kinematics).
    #[error("robot: {0}")]
    Robot(#[from] interplay_robot::RobotError),
    /// An error from the human crate (body model, clip, npz).
    #[error("human: {0}")]
    Human(#[from] interplay_human::HumanError),
    /// A clip cannot be retargeted as given.
    #[error("clip `{clip}`: {message}")]
    Clip {
        /// The clip name.
        clip: String,
        /// What is wrong.
        message: String,
    },
    /// A parameter is out of range or unknown.
    #[error("parameter `{key}`: {message}")]
    Param {
        /// The parameter name (dotted path).
        key: String,
        /// What is wrong.
        message: String,
    },
    /// A file could not be read or written.
    #[error("{path}: {message}")]
    File {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// The optimisation produced NaN or infinity.
    #[error("clip `{clip}`: non-finite value in {stage}")]
    NonFinite {
        /// The clip name.
        clip: String,
        /// The stage (`shape fit`, `motion fit`, ...).
        stage: &'static str,
    },
}

impl RetargetError {
    /// Shorthand for [`RetargetError::Param`].
    pub fn param(key: impl Into<String>, message: impl Into<String>) -> Self {
        Self::Param {
            key: key.into(),
            message: message.into(),
        }
    }

    /// Shorthand for [`RetargetError::Clip`].
    pub fn clip(clip: impl Into<String>, message: impl Into<String>) -> Self {
        Self::Clip {
            clip: clip.into(),
            message: message.into(),
        }
    }
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, RetargetError>;
