//! Robot state read from and written to a scene.
//!
//! Poses are nalgebra `Isometry3<f64>` (world frame, z up; the quaternion is stored i, j, k, w
//! in memory). Linear velocities are those of the link frame's origin, angular velocities are
//! world-frame, all in SI units.

use nalgebra::{Isometry3, Vector3};

/// The full settable state of one robot (for reference-state initialization and resets).
#[derive(Clone, Debug, PartialEq)]
pub struct RobotState {
    /// World pose of the root link frame.
    pub root_pose: Isometry3<f64>,
    /// World linear velocity of the root link frame's origin (m/s).
    pub root_linvel: Vector3<f64>,
    /// World angular velocity of the root link (rad/s).
    pub root_angvel: Vector3<f64>,
    /// Joint positions (rad), in the robot's joint order.
    pub joint_pos: Vec<f64>,
    /// Joint velocities (rad/s), in the robot's joint order.
    pub joint_vel: Vec<f64>,
}

/// The world pose and velocity of one link.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkState {
    /// World pose of the link frame.
    pub pose: Isometry3<f64>,
    /// World linear velocity of the link frame's origin (m/s).
    pub linvel: Vector3<f64>,
    /// World angular velocity (rad/s).
    pub angvel: Vector3<f64>,
}

impl RobotState {
    /// A state at rest: root at `root_pose`, joints at `joint_pos`, all velocities zero.
    pub fn at_rest(root_pose: Isometry3<f64>, joint_pos: Vec<f64>) -> Self {
        let n = joint_pos.len();
        RobotState {
            root_pose,
            root_linvel: Vector3::zeros(),
            root_angvel: Vector3::zeros(),
            joint_pos,
            joint_vel: vec![0.0; n],
        }
    }

    /// All numbers of the state, in a fixed order (root translation, quaternion w x y z,
    /// linear and angular velocity, joint positions, joint velocities).
    pub fn to_flat(&self) -> Vec<f64> {
        let t = self.root_pose.translation.vector;
        let q = self.root_pose.rotation.quaternion();
        let mut out = vec![t.x, t.y, t.z, q.w, q.i, q.j, q.k];
        out.extend(self.root_linvel.iter());
        out.extend(self.root_angvel.iter());
        out.extend(&self.joint_pos);
        out.extend(&self.joint_vel);
        out
    }
}

/// Appends the little-endian bytes of every value (for bit-exact comparisons and hashes).
pub fn push_bytes(out: &mut Vec<u8>, values: impl IntoIterator<Item = f64>) {
    for v in values {
        out.extend_from_slice(&v.to_le_bytes());
    }
}
