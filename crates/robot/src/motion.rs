//! [`RobotMotion`]: one robot's motion over a clip, the one type that retargeting produces, the
//! reference files store and the env tracks.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// One robot's motion at some frame rate: root pose and joint angles per frame, and the
/// per-link contact mask that says which links are meant to touch the partner.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RobotMotion {
    /// Root (pelvis) world positions (m), one per frame.
    pub root_pos: Vec<Vector3<f64>>,
    /// Root world orientations, one per frame (written `w, x, y, z` to files).
    pub root_rot: Vec<UnitQuaternion<f64>>,
    /// Joint angles (rad), `frames × dof`, row-major, model `q` order.
    pub q: Vec<f64>,
    /// Contact mask, `frames × links` (model link order; `true`: the link is meant to touch
    /// the partner). Empty until the contacts are mapped (retargeting does it last).
    pub contact: Vec<Vec<bool>>,
}

impl RobotMotion {
    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.root_pos.len()
    }

    /// Root pose of frame `t`.
    pub fn root(&self, t: usize) -> Isometry3<f64> {
        Isometry3::from_parts(Translation3::from(self.root_pos[t]), self.root_rot[t])
    }

    /// Joint angles of frame `t` (`dof` entries).
    pub fn q_at(&self, t: usize, dof: usize) -> &[f64] {
        &self.q[t * dof..(t + 1) * dof]
    }
}
