//! The error type of the renderer and its writers.

use std::path::PathBuf;

/// Everything that can go wrong while building a scene, rendering or writing images.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// A camera parameter is out of range (field of view, coincident eye and target, ...).
    #[error("invalid camera: {0}")]
    InvalidCamera(String),
    /// A frame's size is zero, too large, or its buffer length disagrees with it.
    #[error("invalid frame: {0}")]
    InvalidFrame(String),
    /// A body's pose or shape holds NaN or infinite numbers.
    #[error("scene body {index}: {what} is not finite")]
    NonFiniteBody {
        /// Index of the body in [`crate::Scene::bodies`].
        index: usize,
        /// Which part is not finite (`pose`, `shape`).
        what: &'static str,
    },
    /// The number of link poses does not match the robot model.
    #[error("robot '{robot}': expected {expected} link poses (one per link), got {got}")]
    LinkPoseCount {
        /// Robot model name.
        robot: String,
        /// Number of links of the model.
        expected: usize,
        /// Number of poses passed.
        got: usize,
    },
    /// A highlight names a link the robot does not have.
    #[error(
        "robot '{robot}': highlight link index {link} is out of range (model has {links} links)"
    )]
    HighlightLink {
        /// Robot model name.
        robot: String,
        /// The offending link index.
        link: usize,
        /// Number of links of the model.
        links: usize,
    },
    /// A GIF parameter is out of range (fps, frame size).
    #[error("GIF {path}: {message}")]
    InvalidGif {
        /// The output file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The PNG or GIF encoder failed.
    #[error("{path}: encoding failed: {message}")]
    Encode {
        /// The output file.
        path: PathBuf,
        /// The encoder's message.
        message: String,
    },
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, RenderError>;
