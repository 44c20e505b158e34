//! The simulator's own description of an articulated robot: links with inertials and primitive
//! collision shapes, revolute joints with origins, axes and limits.
//!
//! It is built from an `interplay_robot::RobotModel` (see [`crate::robot_adapter`]) or by hand
//! in tests, and validated once before any physics object is created, so a bad model gives a
//! [`SimError`] naming the link or joint instead of a panic inside rapier.
//!
//! All quantities are SI, f64, expressed in the frame named on each field. Poses are nalgebra
//! `Isometry3<f64>` (its quaternion is stored i, j, k, w in memory; construct it with
//! `UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z))`).

use nalgebra::{Isometry3, Matrix3, Unit, Vector3};

use crate::error::SimError;

/// A primitive collision shape in its own frame (z is the axis of capsules and cylinders).
#[derive(Clone, Debug, PartialEq)]
pub enum ShapeKind {
    /// A ball of the given radius (m).
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// A capsule along z: `length` is the distance between the two cap centres (m).
    Capsule {
        /// Radius (m).
        radius: f64,
        /// Distance between the cap centres (m).
        length: f64,
    },
    /// A cylinder along z with the given full length (m).
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Full length (m).
        length: f64,
    },
    /// A box with the given half extents along x, y, z (m).
    Box {
        /// Half extents (m).
        half_extents: Vector3<f64>,
    },
}

/// A collision shape placed in its link frame.
#[derive(Clone, Debug, PartialEq)]
pub struct ShapeSpec {
    /// The shape.
    pub kind: ShapeKind,
    /// Pose of the shape frame in the link frame.
    pub origin: Isometry3<f64>,
}

/// One rigid link.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkSpec {
    /// Link name (unique within the robot).
    pub name: String,
    /// Mass (kg), strictly positive.
    pub mass: f64,
    /// Centre of mass in the link frame (m).
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass, in the link frame's orientation (kg m²).
    pub inertia: Matrix3<f64>,
    /// Collision shapes of this link (may be empty).
    pub shapes: Vec<ShapeSpec>,
}

/// One revolute joint between a parent and a child link.
#[derive(Clone, Debug, PartialEq)]
pub struct JointSpec {
    /// Joint name (unique within the robot).
    pub name: String,
    /// Index of the parent link in [`ArticulationSpec::links`].
    pub parent: usize,
    /// Index of the child link in [`ArticulationSpec::links`].
    pub child: usize,
    /// Pose of the joint frame (= child frame at q = 0) in the parent frame.
    pub origin: Isometry3<f64>,
    /// Rotation axis in the joint (child) frame; a positive angle is a right-hand rotation.
    pub axis: Unit<Vector3<f64>>,
    /// Lower position limit (rad).
    pub lower: f64,
    /// Upper position limit (rad).
    pub upper: f64,
    /// Effort (torque) limit (N m), strictly positive.
    pub effort: f64,
    /// Velocity limit (rad/s), strictly positive.
    pub velocity: f64,
}

/// A floating-base articulation: link 0 is the root; every other link has exactly one parent
/// joint, and joints are listed so that a parent link always comes before its child.
#[derive(Clone, Debug, PartialEq)]
pub struct ArticulationSpec {
    /// Robot name.
    pub name: String,
    /// Links; index 0 is the floating root.
    pub links: Vec<LinkSpec>,
    /// Revolute joints; the actuated joint order of the robot.
    pub joints: Vec<JointSpec>,
    /// Link pairs (by index) that never collide even when self-collision is on.
    pub contact_excludes: Vec<(usize, usize)>,
}

impl ArticulationSpec {
    /// Index of the link with this name.
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }

    /// Index of the joint with this name.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Total mass (kg).
    pub fn total_mass(&self) -> f64 {
        self.links.iter().map(|l| l.mass).sum()
    }

    /// World poses of all links for root pose `root` and joint positions `q` (joint order).
    pub fn fk(&self, root: &Isometry3<f64>, q: &[f64]) -> Vec<Isometry3<f64>> {
        let mut poses = vec![*root; self.links.len()];
        for (joint, &qj) in self.joints.iter().zip(q) {
            let motion = nalgebra::UnitQuaternion::from_axis_angle(&joint.axis, qj);
            poses[joint.child] = poses[joint.parent] * joint.origin * motion;
        }
        poses
    }

    /// Lowest world z of any collision shape for the given link poses (m).
    pub fn lowest_point(&self, poses: &[Isometry3<f64>]) -> f64 {
        let mut lowest = f64::INFINITY;
        for (link, pose) in self.links.iter().zip(poses) {
            for shape in &link.shapes {
                lowest = lowest.min(shape_lowest_z(&(pose * shape.origin), &shape.kind));
            }
        }
        lowest
    }

    /// Checks every invariant the rapier builder relies on.
    pub fn validate(&self) -> Result<(), SimError> {
        if self.links.is_empty() {
            return Err(SimError::invalid(
                &self.name,
                "links",
                "the robot has no link",
            ));
        }
        for link in &self.links {
            validate_link(&self.name, link)?;
        }
        self.validate_tree()?;
        for joint in &self.joints {
            validate_joint(&self.name, joint)?;
        }
        for &(a, b) in &self.contact_excludes {
            if a >= self.links.len() || b >= self.links.len() {
                return Err(SimError::invalid(
                    &self.name,
                    "contact_excludes",
                    format!("link index pair ({a}, {b}) out of range"),
                ));
            }
        }
        Ok(())
    }

    fn validate_tree(&self) -> Result<(), SimError> {
        let n = self.links.len();
        let mut has_parent = vec![false; n];
        let mut reached = vec![false; n];
        reached[0] = true;
        for joint in &self.joints {
            let what = format!("joints.{}", joint.name);
            if joint.parent >= n || joint.child >= n {
                return Err(SimError::invalid(
                    &self.name,
                    what,
                    "link index out of range",
                ));
            }
            if joint.child == 0 {
                return Err(SimError::invalid(
                    &self.name,
                    what,
                    "the root link cannot be a child",
                ));
            }
            if has_parent[joint.child] {
                let msg = format!(
                    "link `{}` has two parent joints",
                    self.links[joint.child].name
                );
                return Err(SimError::invalid(&self.name, what, msg));
            }
            if !reached[joint.parent] {
                let msg = "its parent link is not connected to the root by an earlier joint";
                return Err(SimError::invalid(&self.name, what, msg));
            }
            has_parent[joint.child] = true;
            reached[joint.child] = true;
        }
        if let Some(i) = (1..n).find(|&i| !has_parent[i]) {
            let what = format!("links.{}", self.links[i].name);
            return Err(SimError::invalid(
                &self.name,
                what,
                "link is not attached by a joint",
            ));
        }
        Ok(())
    }
}

fn shape_lowest_z(pose: &Isometry3<f64>, kind: &ShapeKind) -> f64 {
    let c = pose.translation.vector;
    let axis = pose.rotation * Vector3::z();
    match kind {
        ShapeKind::Sphere { radius } => c.z - radius,
        ShapeKind::Capsule { radius, length } => c.z - (axis.z.abs() * length / 2.0) - radius,
        ShapeKind::Cylinder { radius, length } => {
            c.z - axis.z.abs() * length / 2.0 - radius * (1.0 - axis.z * axis.z).max(0.0).sqrt()
        }
        ShapeKind::Box { half_extents: h } => {
            let m = pose.rotation.to_rotation_matrix();
            let m = m.matrix();
            c.z - (0..3).map(|i| m[(2, i)].abs() * h[i]).sum::<f64>()
        }
    }
}

fn validate_link(robot: &str, link: &LinkSpec) -> Result<(), SimError> {
    let what = format!("links.{}", link.name);
    if !(link.mass.is_finite() && link.mass > 0.0) {
        let msg = format!("mass must be finite and > 0, got {}", link.mass);
        return Err(SimError::invalid(robot, format!("{what}.mass"), msg));
    }
    if !link.com.iter().all(|v| v.is_finite()) {
        return Err(SimError::invalid(
            robot,
            format!("{what}.com"),
            "non-finite centre of mass",
        ));
    }
    validate_inertia(robot, &what, &link.inertia)?;
    for shape in &link.shapes {
        validate_shape(robot, &what, shape)?;
    }
    Ok(())
}

fn validate_inertia(robot: &str, what: &str, inertia: &Matrix3<f64>) -> Result<(), SimError> {
    let key = format!("{what}.inertia");
    if !inertia.iter().all(|v| v.is_finite()) {
        return Err(SimError::invalid(robot, key, "non-finite inertia"));
    }
    let asym = (inertia - inertia.transpose()).abs().max();
    if asym > 1e-9 * inertia.abs().max().max(1.0) {
        return Err(SimError::invalid(
            robot,
            key,
            "inertia matrix is not symmetric",
        ));
    }
    let eig = inertia.symmetric_eigenvalues();
    if eig.iter().any(|&e| e <= 0.0) {
        let msg = format!("inertia must be positive definite, eigenvalues {eig:?}");
        return Err(SimError::invalid(robot, key, msg));
    }
    Ok(())
}

fn validate_shape(robot: &str, what: &str, shape: &ShapeSpec) -> Result<(), SimError> {
    let ok = |v: f64| v.is_finite() && v > 0.0;
    let dims_ok = match &shape.kind {
        ShapeKind::Sphere { radius } => ok(*radius),
        ShapeKind::Capsule { radius, length } => {
            ok(*radius) && length.is_finite() && *length >= 0.0
        }
        ShapeKind::Cylinder { radius, length } => ok(*radius) && ok(*length),
        ShapeKind::Box { half_extents } => half_extents.iter().all(|v| ok(*v)),
    };
    let pose_ok = shape
        .origin
        .translation
        .vector
        .iter()
        .all(|v| v.is_finite())
        && shape.origin.rotation.coords.iter().all(|v| v.is_finite());
    if dims_ok && pose_ok {
        Ok(())
    } else {
        let msg = format!("invalid collision shape {:?}", shape.kind);
        Err(SimError::invalid(robot, format!("{what}.collision"), msg))
    }
}

fn validate_joint(robot: &str, joint: &JointSpec) -> Result<(), SimError> {
    let what = format!("joints.{}", joint.name);
    let finite_pose = joint
        .origin
        .translation
        .vector
        .iter()
        .all(|v| v.is_finite())
        && joint.origin.rotation.coords.iter().all(|v| v.is_finite());
    if !finite_pose || !joint.axis.iter().all(|v| v.is_finite()) {
        return Err(SimError::invalid(robot, what, "non-finite origin or axis"));
    }
    if joint.lower.is_nan() || joint.upper.is_nan() || joint.lower > joint.upper {
        let msg = format!(
            "limits [{}, {}] are not an interval",
            joint.lower, joint.upper
        );
        return Err(SimError::invalid(robot, format!("{what}.limit"), msg));
    }
    if !(joint.effort.is_finite() && joint.effort > 0.0) {
        let msg = format!("effort limit must be finite and > 0, got {}", joint.effort);
        return Err(SimError::invalid(
            robot,
            format!("{what}.limit.effort"),
            msg,
        ));
    }
    if joint.velocity.is_nan() || joint.velocity <= 0.0 {
        let msg = format!("velocity limit must be > 0, got {}", joint.velocity);
        return Err(SimError::invalid(
            robot,
            format!("{what}.limit.velocity"),
            msg,
        ));
    }
    Ok(())
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
pub(crate) mod tests {
    use super::*;

    /// A two-link pendulum: a heavy root and one arm along +x on a y-axis hinge.
    pub(crate) fn pendulum() -> ArticulationSpec {
        let link = |name: &str, mass: f64, com: Vector3<f64>| LinkSpec {
            name: name.into(),
            mass,
            com,
            inertia: Matrix3::from_diagonal_element(0.01),
            shapes: vec![ShapeSpec {
                kind: ShapeKind::Sphere { radius: 0.05 },
                origin: Isometry3::identity(),
            }],
        };
        ArticulationSpec {
            name: "pendulum".into(),
            links: vec![
                link("base", 10.0, Vector3::zeros()),
                link("arm", 1.0, Vector3::new(0.5, 0.0, 0.0)),
            ],
            joints: vec![JointSpec {
                name: "hinge".into(),
                parent: 0,
                child: 1,
                origin: Isometry3::translation(0.0, 0.0, 0.0),
                axis: Vector3::y_axis(),
                lower: -3.0,
                upper: 3.0,
                effort: 100.0,
                velocity: 10.0,
            }],
            contact_excludes: vec![],
        }
    }

    #[test]
    fn valid_pendulum_passes() {
        assert!(pendulum().validate().is_ok());
    }

    #[test]
    fn negative_mass_is_rejected_with_link_name() {
        let mut spec = pendulum();
        spec.links[1].mass = -1.0;
        let err = spec.validate().unwrap_err().to_string();
        assert!(err.contains("links.arm.mass"), "{err}");
    }

    #[test]
    fn non_positive_definite_inertia_is_rejected() {
        let mut spec = pendulum();
        spec.links[1].inertia = Matrix3::from_diagonal(&Vector3::new(0.01, 0.01, -0.01));
        let err = spec.validate().unwrap_err().to_string();
        assert!(err.contains("links.arm.inertia"), "{err}");
    }

    #[test]
    fn orphan_link_and_bad_limits_are_rejected() {
        let mut spec = pendulum();
        spec.joints.clear();
        assert!(
            spec.validate()
                .unwrap_err()
                .to_string()
                .contains("links.arm")
        );
        let mut spec = pendulum();
        spec.joints[0].lower = 1.0;
        spec.joints[0].upper = -1.0;
        assert!(
            spec.validate()
                .unwrap_err()
                .to_string()
                .contains("joints.hinge.limit")
        );
        let mut spec = pendulum();
        spec.joints[0].effort = 0.0;
        assert!(spec.validate().unwrap_err().to_string().contains("effort"));
    }
}
