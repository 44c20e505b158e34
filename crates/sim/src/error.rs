//! Errors of the simulation crate.

use thiserror::Error;

/// Everything that can go wrong when building or driving a scene.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SimError {
    /// The robot model is unusable for simulation (names the robot, the key and why).
    #[error("robot `{robot}`: {key}: {message}")]
    InvalidModel {
        /// Robot name.
        robot: String,
        /// Key path of the offending element, e.g. `links.pelvis.mass`.
        key: String,
        /// What is wrong.
        message: String,
    },
    /// A gain, default-pose or other per-joint table names a joint the robot does not have.
    #[error("robot `{robot}`: {table}: unknown joint `{joint}`")]
    UnknownJoint {
        /// Robot name.
        robot: String,
        /// The table that names it, e.g. `pd.kp`.
        table: String,
        /// The unknown name.
        joint: String,
    },
    /// A per-joint table misses a joint the robot has.
    #[error("robot `{robot}`: {table}: no value for joint `{joint}`")]
    MissingJoint {
        /// Robot name.
        robot: String,
        /// The table, e.g. `pd.kp`.
        table: String,
        /// The joint without a value.
        joint: String,
    },
    /// A numeric parameter is out of its valid range.
    #[error("{key}: {message}")]
    InvalidParameter {
        /// Key path, e.g. `sim.dt`.
        key: String,
        /// What is wrong.
        message: String,
    },
    /// An input vector has the wrong length.
    #[error("{what}: expected {expected} values, got {got}")]
    WrongLength {
        /// What the vector is, e.g. `action of robot 1`.
        what: String,
        /// Expected length.
        expected: usize,
        /// Given length.
        got: usize,
    },
    /// An input value is NaN or infinite.
    #[error("{what}: non-finite value {value} at index {index}")]
    NonFinite {
        /// What the vector is.
        what: String,
        /// Index of the first bad value.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A robot index is out of range.
    #[error("robot index {index} out of range (scene has {count} robots)")]
    NoSuchRobot {
        /// The index asked for.
        index: usize,
        /// Robots in the scene.
        count: usize,
    },
    /// The scene is unhealthy (see [`crate::health::Health`]) and must be reset before stepping.
    #[error("scene is unhealthy ({0}); reset it before stepping")]
    Unhealthy(String),
    /// A snapshot does not belong to this scene.
    #[error("snapshot does not match this scene: {0}")]
    SnapshotMismatch(String),
}

impl SimError {
    pub(crate) fn invalid(
        robot: &str,
        key: impl Into<String>,
        message: impl Into<String>,
    ) -> SimError {
        SimError::InvalidModel {
            robot: robot.to_string(),
            key: key.into(),
            message: message.into(),
        }
    }

    pub(crate) fn param(key: impl Into<String>, message: impl Into<String>) -> SimError {
        SimError::InvalidParameter {
            key: key.into(),
            message: message.into(),
        }
    }
}

/// Checks that `values` has `expected` entries, all finite.
pub(crate) fn check_vector(what: &str, values: &[f64], expected: usize) -> Result<(), SimError> {
    if values.len() != expected {
        return Err(SimError::WrongLength {
            what: what.to_string(),
            expected,
            got: values.len(),
        });
    }
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(SimError::NonFinite {
            what: what.to_string(),
            index,
            value: values[index],
        }),
        None => Ok(()),
    }
}
