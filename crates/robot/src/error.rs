//! The error type of `interplay-robot`.

use std::path::PathBuf;

/// Everything that can go wrong while loading or evaluating a robot model.
///
/// Every variant names the file (or source name) it came from and, where there is one,
/// the element, key or name at fault.
#[derive(Debug, thiserror::Error)]
pub enum RobotError {
    /// No built-in robot has that name.
    #[error("unknown built-in robot `{name}` (known: {known}); or give a URDF and robot config")]
    UnknownBuiltin {
        /// The name asked for.
        name: String,
        /// The built-in names.
        known: String,
    },
    /// A command-line robot is neither a built-in name nor a file.
    #[error(
        "unknown robot '{target}': expected a built-in name ({known}) or a path to a URDF or robot config file"
    )]
    UnknownTarget {
        /// What was given.
        target: String,
        /// The built-in names.
        known: String,
    },
    /// A file could not be read.
    #[error("{path}: cannot read file: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The URDF text is malformed at a known element (bad number, unknown joint type, ...).
    #[error("{source_name}: line {line}: {element}: {message}")]
    UrdfElement {
        /// File name or caller-chosen source name.
        source_name: String,
        /// 1-based line of the element.
        line: usize,
        /// The element, e.g. `joint 'knee' <origin> attribute xyz`.
        element: String,
        /// What is wrong.
        message: String,
    },
    /// urdf-rs rejected the text and our own scan found nothing more specific.
    #[error("{source_name}: URDF parse error: {message}")]
    UrdfParse {
        /// File name or caller-chosen source name.
        source_name: String,
        /// urdf-rs's message.
        message: String,
    },
    /// The URDF parsed, but its tree is invalid (missing link, cycle, several roots, ...).
    #[error("{source_name}: {element}: {message}")]
    UrdfTree {
        /// File name or caller-chosen source name.
        source_name: String,
        /// The element at fault, e.g. `joint 'knee'`.
        element: String,
        /// What is wrong.
        message: String,
    },
    /// A robot config file could not be parsed (YAML syntax, unknown key, wrong type).
    #[error("{file}: {message}")]
    ConfigParse {
        /// The config file (or source name).
        file: String,
        /// serde-saphyr's message, which includes line and column.
        message: String,
    },
    /// A robot config is well-formed YAML but inconsistent with the robot model.
    #[error("{file}: line {line}: key `{key}`: {message}")]
    ConfigInvalid {
        /// The config file (or source name).
        file: String,
        /// 1-based line where the offending value first appears (0 if unknown).
        line: usize,
        /// Dotted key path, e.g. `joints.left_knee_jont`.
        key: String,
        /// What is wrong.
        message: String,
    },
    /// A slice passed to a kinematics function has the wrong length.
    #[error("{what}: expected length {expected}, got {got}")]
    Dimension {
        /// Which argument.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
}

/// `Result` with [`RobotError`].
pub type Result<T> = std::result::Result<T, RobotError>;
