//! interplay-robot: URDF robot models, forward kinematics, keypoint Jacobians and robot configs.
//!
//! - [`RobotModel`]: a kinematic tree loaded from any URDF ([`RobotModel::from_urdf_file`]) with
//!   fixed, revolute, continuous and prismatic joints and a floating base at link 0.
//! - [`builtin`]: the built-in robots (`assets/robots/<name>/`), by name: [`Robot::builtin`].
//! - [`kinematics`]: forward kinematics (single and batched), keypoints, analytic Jacobians of
//!   keypoint positions with respect to root pose and joint angles.
//! - [`RobotConfig`]: the per-robot YAML (default pose, PD gains, keypoints, SMPL
//!   correspondence, ...), checked against the model by name.
//! - [`Robot`]: a model and its validated config.
//!
//! Conventions: world z-up, SI units, `f64` nalgebra types. nalgebra's `UnitQuaternion` stores
//! `i, j, k, w` internally; files store quaternions `w, x, y, z` (see [`quat_wxyz`]).
//! Joint-position vectors `q` list the actuated joints in URDF order; for H1 that is the MJCF
//! depth-first order ([`H1_JOINT_NAMES`]).

pub mod builtin;
pub mod config;
pub mod error;
pub mod kinematics;
pub mod model;
pub mod motion;
mod robot;
mod urdf;

pub use builtin::{
    BUILTIN, BuiltinRobot, DEFAULT_ROBOT, H1_CONFIG_YAML, H1_URDF, RobotTarget, builtin,
    builtin_names,
};
pub use config::{
    BodySetNames, ExtendedKeypoint, JointConfig, JointOverride, ResolvedConfig, RobotConfig,
    SMPL_JOINT_NAMES,
};
pub use error::{Result, RobotError};
pub use kinematics::{Keypoint, KeypointSet, ROOT_DOF, perturb_root};
pub use model::{
    Collision, Inertial, Joint, JointDynamics, JointKind, JointLimit, Link, RobotModel, Shape,
    quat_from_wxyz, quat_wxyz, rotation_from_rpy,
};
pub use motion::RobotMotion;
pub use robot::Robot;

/// H1 actuated joint names in MJCF depth-first order: the single source of truth for H1 joint
/// order. The embedded URDF is checked against it.
pub const H1_JOINT_NAMES: [&str; 19] = [
    "left_hip_yaw_joint",
    "left_hip_roll_joint",
    "left_hip_pitch_joint",
    "left_knee_joint",
    "left_ankle_joint",
    "right_hip_yaw_joint",
    "right_hip_roll_joint",
    "right_hip_pitch_joint",
    "right_knee_joint",
    "right_ankle_joint",
    "torso_joint",
    "left_shoulder_pitch_joint",
    "left_shoulder_roll_joint",
    "left_shoulder_yaw_joint",
    "left_elbow_joint",
    "right_shoulder_pitch_joint",
    "right_shoulder_roll_joint",
    "right_shoulder_yaw_joint",
    "right_elbow_joint",
];
