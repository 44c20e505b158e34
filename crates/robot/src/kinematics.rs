//! Forward kinematics, keypoints and analytic keypoint Jacobians.
//!
//! # Root-pose parameterization of the Jacobian
//!
//! Columns of [`RobotModel::keypoint_jacobian`] are ordered
//! `[δt_x, δt_y, δt_z, δθ_x, δθ_y, δθ_z, δq_0, …, δq_{dof-1}]`, where the perturbed root pose is
//!
//! ```text
//! t' = t + δt                      (translation, world frame)
//! R' = R · exp([δθ]×)              (rotation, a local angular perturbation in the root frame)
//! q' = q + δq
//! ```
//!
//! [`perturb_root`] applies exactly this update, so a Gauss–Newton step computed with the
//! Jacobian can be applied with it.

use nalgebra::{DMatrix, Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::error::{Result, RobotError};
use crate::model::{JointKind, RobotModel};

/// Number of root-pose columns at the front of a keypoint Jacobian (3 translation + 3 rotation).
pub const ROOT_DOF: usize = 6;

/// A point rigidly attached to a link: `link_pose * offset`.
#[derive(Debug, Clone, PartialEq)]
pub struct Keypoint {
    /// Keypoint name (a link name, or an extended point such as `left_hand_link`).
    pub name: String,
    /// Index in [`RobotModel::links`].
    pub link: usize,
    /// Offset in the link frame (m).
    pub offset: Vector3<f64>,
}

/// An ordered set of keypoints.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct KeypointSet {
    /// The keypoints, in output order.
    pub points: Vec<Keypoint>,
}

impl KeypointSet {
    /// One keypoint per link origin, in link order.
    pub fn links(model: &RobotModel) -> Self {
        let points = model
            .links
            .iter()
            .enumerate()
            .map(|(i, l)| Keypoint {
                name: l.name.clone(),
                link: i,
                offset: Vector3::zeros(),
            })
            .collect();
        KeypointSet { points }
    }

    /// Number of keypoints.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether the set is empty.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Keypoint names, in order.
    pub fn names(&self) -> Vec<&str> {
        self.points.iter().map(|p| p.name.as_str()).collect()
    }

    /// Position of the keypoint called `name`.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.points.iter().position(|p| p.name == name)
    }

    /// World positions from link world poses (as returned by [`RobotModel::fk`]).
    pub fn positions(&self, link_poses: &[Isometry3<f64>]) -> Result<Vec<Vector3<f64>>> {
        let mut out = Vec::with_capacity(self.len());
        self.positions_into(link_poses, &mut out)?;
        Ok(out)
    }

    /// Like [`KeypointSet::positions`], reusing `out`.
    pub fn positions_into(
        &self,
        link_poses: &[Isometry3<f64>],
        out: &mut Vec<Vector3<f64>>,
    ) -> Result<()> {
        out.clear();
        for p in &self.points {
            let pose = link_poses.get(p.link).ok_or(RobotError::Dimension {
                what: "link poses",
                expected: p.link + 1,
                got: link_poses.len(),
            })?;
            out.push((pose * nalgebra::Point3::from(p.offset)).coords);
        }
        Ok(())
    }
}

/// Applies a root perturbation `[δt (world), δθ (root frame)]` as documented in the module docs.
pub fn perturb_root(root: &Isometry3<f64>, delta: &[f64; 6]) -> Isometry3<f64> {
    let dt = Vector3::new(delta[0], delta[1], delta[2]);
    let dtheta = Vector3::new(delta[3], delta[4], delta[5]);
    Isometry3::from_parts(
        Translation3::from(root.translation.vector + dt),
        root.rotation * UnitQuaternion::from_scaled_axis(dtheta),
    )
}

fn check_len(what: &'static str, expected: usize, got: usize) -> Result<()> {
    if expected == got {
        Ok(())
    } else {
        Err(RobotError::Dimension {
            what,
            expected,
            got,
        })
    }
}

impl RobotModel {
    /// The motion of joint `joint` at position `value` (identity for fixed joints).
    pub fn joint_motion(&self, joint: usize, value: f64) -> Isometry3<f64> {
        let j = &self.joints[joint];
        match j.kind {
            JointKind::Fixed => Isometry3::identity(),
            JointKind::Revolute | JointKind::Continuous => Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_axis_angle(&j.axis, value),
            ),
            JointKind::Prismatic => Isometry3::from_parts(
                Translation3::from(j.axis.into_inner() * value),
                UnitQuaternion::identity(),
            ),
        }
    }

    /// World poses of all links (in [`RobotModel::links`] order) for root pose `root` and
    /// joint positions `q` (length [`RobotModel::dof`]).
    pub fn fk(&self, root: &Isometry3<f64>, q: &[f64]) -> Result<Vec<Isometry3<f64>>> {
        let mut out = Vec::with_capacity(self.links.len());
        self.fk_into(root, q, &mut out)?;
        Ok(out)
    }

    /// Like [`RobotModel::fk`], reusing `out` (resized to the number of links).
    pub fn fk_into(
        &self,
        root: &Isometry3<f64>,
        q: &[f64],
        out: &mut Vec<Isometry3<f64>>,
    ) -> Result<()> {
        check_len("q", self.dof(), q.len())?;
        out.clear();
        out.resize(self.links.len(), Isometry3::identity());
        self.fk_slice(root, q, out);
        Ok(())
    }

    /// FK writing into a slice of exactly `links.len()` poses (links are topologically ordered).
    fn fk_slice(&self, root: &Isometry3<f64>, q: &[f64], out: &mut [Isometry3<f64>]) {
        for (i, link) in self.links.iter().enumerate() {
            out[i] = match link.parent_joint {
                None => *root,
                Some(j) => {
                    let joint = &self.joints[j];
                    let value = self.dof_of_joint[j].map_or(0.0, |d| q[d]);
                    out[joint.parent_link] * joint.origin * self.joint_motion(j, value)
                }
            };
        }
    }

    /// FK over `roots.len()` frames: `qs` holds the frames' joint vectors back to back
    /// (`frames × dof`, row-major); `out` is resized to `frames × links` poses, frame-major.
    pub fn fk_batch(
        &self,
        roots: &[Isometry3<f64>],
        qs: &[f64],
        out: &mut Vec<Isometry3<f64>>,
    ) -> Result<()> {
        let (dof, nl) = (self.dof(), self.links.len());
        check_len("qs (frames × dof)", roots.len() * dof, qs.len())?;
        out.clear();
        out.resize(roots.len() * nl, Isometry3::identity());
        for (f, root) in roots.iter().enumerate() {
            let q = &qs[f * dof..(f + 1) * dof];
            self.fk_slice(root, q, &mut out[f * nl..(f + 1) * nl]);
        }
        Ok(())
    }

    /// World positions of `keypoints` for root pose `root` and joint positions `q`.
    pub fn keypoint_positions(
        &self,
        keypoints: &KeypointSet,
        root: &Isometry3<f64>,
        q: &[f64],
    ) -> Result<Vec<Vector3<f64>>> {
        keypoints.positions(&self.fk(root, q)?)
    }

    /// Jacobian of the stacked keypoint positions (`3K` rows: x, y, z of keypoint 0, then 1, …)
    /// with respect to `[root translation (3), root rotation (3), q (dof)]` (`6 + dof`
    /// columns), using the parameterization in the module docs.
    pub fn keypoint_jacobian(
        &self,
        keypoints: &KeypointSet,
        root: &Isometry3<f64>,
        q: &[f64],
    ) -> Result<DMatrix<f64>> {
        let poses = self.fk(root, q)?;
        let mut jac = DMatrix::zeros(3 * keypoints.len(), ROOT_DOF + self.dof());
        self.keypoint_jacobian_into(keypoints, &poses, &mut jac)?;
        Ok(jac)
    }

    /// Fills `jac` (`3K × (6 + dof)`) from link poses computed by [`RobotModel::fk`]; link 0's
    /// pose is the root pose.
    pub fn keypoint_jacobian_into(
        &self,
        keypoints: &KeypointSet,
        link_poses: &[Isometry3<f64>],
        jac: &mut DMatrix<f64>,
    ) -> Result<()> {
        check_len("link poses", self.links.len(), link_poses.len())?;
        check_len("jacobian rows", 3 * keypoints.len(), jac.nrows())?;
        check_len("jacobian columns", ROOT_DOF + self.dof(), jac.ncols())?;
        jac.fill(0.0);
        let root = &link_poses[0];
        let r = root.rotation.to_rotation_matrix();
        for (k, kp) in keypoints.points.iter().enumerate() {
            let p = (link_poses[kp.link] * nalgebra::Point3::from(kp.offset)).coords;
            let row = 3 * k;
            jac.fixed_view_mut::<3, 3>(row, 0).fill_with_identity();
            let local = r.inverse() * (p - root.translation.vector);
            let rot_block = -(r.matrix() * local.cross_matrix());
            jac.fixed_view_mut::<3, 3>(row, 3).copy_from(&rot_block);
            for &dof in self.chain(kp.link) {
                let col = self.joint_column(dof, link_poses, &p);
                jac.fixed_view_mut::<3, 1>(row, ROOT_DOF + dof)
                    .copy_from(&col);
            }
        }
        Ok(())
    }

    /// ∂p/∂q_dof for a world point `p` moved by the joint of `dof`.
    fn joint_column(
        &self,
        dof: usize,
        link_poses: &[Isometry3<f64>],
        p: &Vector3<f64>,
    ) -> Vector3<f64> {
        let joint = &self.joints[self.actuated[dof]];
        let child = &link_poses[joint.child_link];
        let axis = child.rotation * joint.axis.into_inner();
        match joint.kind {
            JointKind::Prismatic => axis,
            _ => axis.cross(&(p - child.translation.vector)),
        }
    }
}
