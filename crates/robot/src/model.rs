//! The kinematic tree: links, joints, inertials and collision shapes.
//!
//! In-memory math types are nalgebra `f64`. nalgebra's `UnitQuaternion` stores its
//! coefficients as `[i, j, k, w]` internally (`coords` = x, y, z, w); files in interplay
//! write quaternions as `w, x, y, z`. Use [`quat_wxyz`] / [`quat_from_wxyz`] to convert.

use std::collections::HashMap;

use nalgebra::{Isometry3, Matrix3, Quaternion, Unit, UnitQuaternion, Vector3};

/// How a joint moves its child link relative to its parent link.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// No motion; contributes no degree of freedom.
    Fixed,
    /// Rotation about `axis` within `[limit.lower, limit.upper]`.
    Revolute,
    /// Rotation about `axis` without position limits.
    Continuous,
    /// Translation along `axis` within `[limit.lower, limit.upper]`.
    Prismatic,
}

impl JointKind {
    /// Whether the joint has one degree of freedom (everything but `Fixed`).
    pub fn is_actuated(self) -> bool {
        self != JointKind::Fixed
    }

    /// The URDF `type` attribute spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            JointKind::Fixed => "fixed",
            JointKind::Revolute => "revolute",
            JointKind::Continuous => "continuous",
            JointKind::Prismatic => "prismatic",
        }
    }
}

/// Position, effort and velocity limits of a joint (rad or m; N·m or N; rad/s or m/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimit {
    /// Lower position limit (`-inf` for continuous joints).
    pub lower: f64,
    /// Upper position limit (`+inf` for continuous joints).
    pub upper: f64,
    /// Maximum effort.
    pub effort: f64,
    /// Maximum speed.
    pub velocity: f64,
}

/// Passive joint dynamics from the URDF `<dynamics>` element (zero when absent).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointDynamics {
    /// Viscous damping (N·m·s/rad).
    pub damping: f64,
    /// Coulomb friction (N·m).
    pub friction: f64,
}

/// One joint of the tree. Its child link's frame is `parent_frame * origin * motion(q)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// URDF joint name.
    pub name: String,
    /// Joint type.
    pub kind: JointKind,
    /// Index of the parent link in [`RobotModel::links`].
    pub parent_link: usize,
    /// Index of the child link in [`RobotModel::links`].
    pub child_link: usize,
    /// Joint frame relative to the parent link frame.
    pub origin: Isometry3<f64>,
    /// Motion axis in the joint frame (unit length).
    pub axis: Unit<Vector3<f64>>,
    /// Limits.
    pub limit: JointLimit,
    /// Passive dynamics.
    pub dynamics: JointDynamics,
}

/// Mass properties of a link.
#[derive(Debug, Clone, PartialEq)]
pub struct Inertial {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the link frame (m).
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass, expressed in the link frame (kg·m²).
    pub inertia: Matrix3<f64>,
}

/// A primitive collision shape, centred at its [`Collision::origin`].
/// Capsules and cylinders lie along their local z axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// Sphere.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// Capsule: a segment of length `2 * half_height` along local z, swept by a sphere.
    Capsule {
        /// Radius (m).
        radius: f64,
        /// Half the segment length, without the caps (m).
        half_height: f64,
    },
    /// Cylinder along local z.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Half the length (m).
        half_height: f64,
    },
    /// Box.
    Box {
        /// Half side lengths (m).
        half_extents: Vector3<f64>,
    },
}

/// One collision shape of a link.
#[derive(Debug, Clone, PartialEq)]
pub struct Collision {
    /// Shape frame relative to the link frame.
    pub origin: Isometry3<f64>,
    /// The shape.
    pub shape: Shape,
}

/// One rigid link of the tree.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// URDF link name.
    pub name: String,
    /// Index in [`RobotModel::joints`] of the joint whose child this link is; `None` for the root.
    pub parent_joint: Option<usize>,
    /// Mass properties (zero mass for a link without `<inertial>`).
    pub inertial: Inertial,
    /// Collision shapes (mesh geometry is skipped).
    pub collisions: Vec<Collision>,
}

/// A kinematic tree with a floating base at link 0.
///
/// - `links` are in depth-first preorder from the root, children visited in URDF joint
///   order, so every parent precedes its children (for our H1 this is the MJCF body order).
/// - `joints` keep the URDF file order; the actuated joints (non-fixed) in that order define
///   the layout of joint-position vectors `q` (length [`RobotModel::dof`]).
#[derive(Debug, Clone)]
pub struct RobotModel {
    /// The `<robot name>`.
    pub name: String,
    /// Links, root first, in topological (depth-first) order.
    pub links: Vec<Link>,
    /// Joints in URDF order.
    pub joints: Vec<Joint>,
    pub(crate) actuated: Vec<usize>,
    pub(crate) dof_of_joint: Vec<Option<usize>>,
    pub(crate) joint_by_name: HashMap<String, usize>,
    pub(crate) link_by_name: HashMap<String, usize>,
    /// For each link, the dof indices on its path to the root (root side first).
    pub(crate) chains: Vec<Vec<usize>>,
}

impl RobotModel {
    /// Assembles a model from links in topological order and joints in URDF order.
    pub(crate) fn assemble(name: String, links: Vec<Link>, joints: Vec<Joint>) -> Self {
        let actuated: Vec<usize> = (0..joints.len())
            .filter(|&j| joints[j].kind.is_actuated())
            .collect();
        let mut dof_of_joint = vec![None; joints.len()];
        for (dof, &j) in actuated.iter().enumerate() {
            dof_of_joint[j] = Some(dof);
        }
        let joint_by_name = index_names(joints.iter().map(|j| j.name.as_str()));
        let link_by_name = index_names(links.iter().map(|l| l.name.as_str()));
        let mut chains: Vec<Vec<usize>> = Vec::with_capacity(links.len());
        for link in &links {
            let chain = match link.parent_joint {
                None => Vec::new(),
                Some(j) => {
                    let mut c = chains[joints[j].parent_link].clone();
                    c.extend(dof_of_joint[j]);
                    c
                }
            };
            chains.push(chain);
        }
        RobotModel {
            name,
            links,
            joints,
            actuated,
            dof_of_joint,
            joint_by_name,
            link_by_name,
            chains,
        }
    }

    /// Number of degrees of freedom (actuated joints), excluding the floating base.
    pub fn dof(&self) -> usize {
        self.actuated.len()
    }

    /// Joint indices of the actuated joints, in `q` order.
    pub fn actuated_joints(&self) -> &[usize] {
        &self.actuated
    }

    /// Names of the actuated joints, in `q` order.
    pub fn dof_names(&self) -> Vec<&str> {
        self.actuated
            .iter()
            .map(|&j| self.joints[j].name.as_str())
            .collect()
    }

    /// Index in [`RobotModel::joints`] of the joint called `name`.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joint_by_name.get(name).copied()
    }

    /// Index in [`RobotModel::links`] of the link called `name`.
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.link_by_name.get(name).copied()
    }

    /// Position in `q` of the actuated joint called `name` (`None` if unknown or fixed).
    pub fn dof_index(&self, name: &str) -> Option<usize> {
        self.joint_index(name).and_then(|j| self.dof_of_joint[j])
    }

    /// Position in `q` of joint index `joint` (`None` for fixed joints or out of range).
    pub fn dof_of_joint(&self, joint: usize) -> Option<usize> {
        self.dof_of_joint.get(joint).copied().flatten()
    }

    /// The dof indices on the path from the root to `link` (root side first).
    pub fn chain(&self, link: usize) -> &[usize] {
        &self.chains[link]
    }

    /// Sum of all link masses (kg).
    pub fn total_mass(&self) -> f64 {
        self.links.iter().map(|l| l.inertial.mass).sum()
    }

    /// Lower and upper position limits of the actuated joints, in `q` order.
    pub fn position_limits(&self) -> (Vec<f64>, Vec<f64>) {
        self.actuated
            .iter()
            .map(|&j| (self.joints[j].limit.lower, self.joints[j].limit.upper))
            .unzip()
    }

    /// Clamps `q` (length [`RobotModel::dof`]) into the joint position limits, in place.
    /// Continuous joints are left alone. Extra or missing entries are ignored.
    pub fn clamp_to_limits(&self, q: &mut [f64]) {
        for (value, &j) in q.iter_mut().zip(&self.actuated) {
            let joint = &self.joints[j];
            if joint.kind != JointKind::Continuous {
                *value = value.clamp(joint.limit.lower, joint.limit.upper);
            }
        }
    }

    /// Whether every entry of `q` lies within its joint's limits.
    pub fn within_limits(&self, q: &[f64]) -> bool {
        q.iter().zip(&self.actuated).all(|(&v, &j)| {
            let l = &self.joints[j].limit;
            self.joints[j].kind == JointKind::Continuous || (l.lower..=l.upper).contains(&v)
        })
    }
}

fn index_names<'a>(names: impl Iterator<Item = &'a str>) -> HashMap<String, usize> {
    names.enumerate().map(|(i, n)| (n.to_owned(), i)).collect()
}

/// Builds a unit quaternion from file order `w, x, y, z` (normalizing it).
pub fn quat_from_wxyz(wxyz: [f64; 4]) -> UnitQuaternion<f64> {
    let [w, x, y, z] = wxyz;
    UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z))
}

/// Returns a unit quaternion in file order `w, x, y, z`.
pub fn quat_wxyz(q: &UnitQuaternion<f64>) -> [f64; 4] {
    [q.w, q.i, q.j, q.k]
}

/// URDF `rpy` (fixed axes x, y, z; R = Rz(yaw) Ry(pitch) Rx(roll)) to a rotation.
pub fn rotation_from_rpy(rpy: [f64; 3]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2])
}
