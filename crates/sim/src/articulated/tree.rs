//! The kinematic tree of one robot in generalized coordinates, and its forward kinematics.
//!
//! Coordinates: a floating base has 6 root DoFs, the world-frame linear velocity of the root
//! link's origin (3, translations along world x, y, z) then the world-frame angular velocity
//! (3, rotations about world axes through the root origin); then one DoF per revolute joint in
//! the model's joint order. A fixed base has no root DoFs. The DoF parent array (`dof_parent`)
//! is what the sparse factorization walks: each DoF's parent is the previous DoF on the path
//! to the root, so `dof_parent[i] < i`.

use nalgebra::{Isometry3, Matrix3, UnitQuaternion, Vector3};

use super::spatial::{Inertia, Motion};
use crate::spec::ArticulationSpec;

/// Static topology and inertials of one robot.
#[derive(Clone, Debug)]
pub(crate) struct Tree {
    /// Root DoFs: 6 (floating) or 0 (fixed).
    pub(crate) nroot: usize,
    /// Total DoFs.
    pub(crate) nv: usize,
    /// Parent DoF of each DoF (`None` at the root of the DoF chain).
    pub(crate) dof_parent: Vec<Option<usize>>,
    /// Strict ancestors of each DoF (flattened `dof_parent` chains).
    pub(crate) anc: Ancestors,
    /// The link whose subtree each DoF moves (root DoFs: link 0).
    pub(crate) dof_link: Vec<usize>,
    /// The last DoF on the path from the root to each link (`None`: the link does not move).
    pub(crate) link_dof: Vec<Option<usize>>,
    /// Joints as (parent link, child link, origin, axis in the child frame).
    pub(crate) joints: Vec<(usize, usize, Isometry3<f64>, Vector3<f64>)>,
    /// Link masses, centres of mass (link frame) and inertias about the COM (link frame).
    pub(crate) mass: Vec<f64>,
    pub(crate) com: Vec<Vector3<f64>>,
    pub(crate) inertia: Vec<Matrix3<f64>>,
}

impl Tree {
    /// Builds the tree of a validated model.
    pub(crate) fn new(spec: &ArticulationSpec, fixed_base: bool) -> Tree {
        let nroot = if fixed_base { 0 } else { 6 };
        let nj = spec.joints.len();
        let nv = nroot + nj;
        let mut dof_parent: Vec<Option<usize>> = (0..nroot).map(|i| i.checked_sub(1)).collect();
        let mut dof_link = vec![0; nroot];
        let mut link_dof = vec![None; spec.links.len()];
        link_dof[0] = nroot.checked_sub(1);
        let mut joints = Vec::with_capacity(nj);
        for (j, joint) in spec.joints.iter().enumerate() {
            // Validated: the parent was reached by an earlier joint, so its DoF is known.
            dof_parent.push(link_dof[joint.parent]);
            dof_link.push(joint.child);
            link_dof[joint.child] = Some(nroot + j);
            joints.push((
                joint.parent,
                joint.child,
                joint.origin,
                joint.axis.into_inner(),
            ));
        }
        Tree {
            nroot,
            nv,
            anc: Ancestors::new(&dof_parent),
            dof_parent,
            dof_link,
            link_dof,
            joints,
            mass: spec.links.iter().map(|l| l.mass).collect(),
            com: spec.links.iter().map(|l| l.com).collect(),
            inertia: spec.links.iter().map(|l| l.inertia).collect(),
        }
    }

    /// Number of links.
    pub(crate) fn nlinks(&self) -> usize {
        self.mass.len()
    }
}

/// Forward-kinematics results of one robot at one configuration (all world frame).
#[derive(Clone, Debug, Default)]
pub(crate) struct Kinematics {
    /// Link frame poses.
    pub(crate) poses: Vec<Isometry3<f64>>,
    /// Motion subspace (unit motion) of each DoF.
    pub(crate) s: Vec<Motion>,
    /// Spatial inertia of each link about the world origin.
    pub(crate) inertia: Vec<Inertia>,
    /// Spatial velocity of each link (filled by [`Kinematics::velocities`]).
    pub(crate) vel: Vec<Motion>,
}

impl Kinematics {
    /// Poses, motion subspaces and world inertias for root pose `root` and joint positions `q`.
    pub(crate) fn update(&mut self, tree: &Tree, root: &Isometry3<f64>, q: &[f64]) {
        let n = tree.nlinks();
        self.poses.resize(n, *root);
        self.s.resize(tree.nv, Motion::ZERO);
        self.inertia.resize(n, Inertia::ZERO);
        self.vel.resize(n, Motion::ZERO);
        self.poses[0] = *root;
        if tree.nroot == 6 {
            let p = root.translation.vector;
            for k in 0..3 {
                let e = Vector3::ith(k, 1.0);
                self.s[k] = Motion {
                    w: Vector3::zeros(),
                    v: e,
                };
                self.s[3 + k] = Motion {
                    w: e,
                    v: p.cross(&e),
                };
            }
        }
        for (j, (parent, child, origin, axis)) in tree.joints.iter().enumerate() {
            let frame = self.poses[*parent] * origin;
            let a = frame.rotation * axis;
            let rot = UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_unchecked(*axis), q[j]);
            self.poses[*child] = frame * rot;
            let p = frame.translation.vector;
            self.s[tree.nroot + j] = Motion {
                w: a,
                v: p.cross(&a),
            };
        }
        for l in 0..n {
            let pose = &self.poses[l];
            let r = pose.rotation.to_rotation_matrix();
            let r = r.matrix();
            let c = pose * nalgebra::Point3::from(tree.com[l]);
            let ic = r * tree.inertia[l] * r.transpose();
            self.inertia[l] = Inertia::from_com(tree.mass[l], &c.coords, &ic);
        }
    }

    /// Spatial velocity of every link for generalized velocity `v` (after [`Self::update`]).
    pub(crate) fn velocities(&mut self, tree: &Tree, v: &[f64]) {
        let mut root = Motion::ZERO;
        for (s, vk) in self.s.iter().zip(v).take(tree.nroot) {
            root = root.add(&s.scaled(*vk));
        }
        self.vel[0] = root;
        for (j, (parent, child, _, _)) in tree.joints.iter().enumerate() {
            let d = tree.nroot + j;
            self.vel[*child] = self.vel[*parent].add(&self.s[d].scaled(v[d]));
        }
    }
}

/// Integrates a configuration over `h` with generalized velocity `v` (semi-implicit Euler):
/// the root origin moves with its linear velocity, the root rotates by `exp(h ω) R`.
pub(crate) fn integrate(tree: &Tree, root: &mut Isometry3<f64>, q: &mut [f64], v: &[f64], h: f64) {
    if tree.nroot == 6 {
        root.translation.vector += Vector3::new(v[0], v[1], v[2]) * h;
        let w = Vector3::new(v[3], v[4], v[5]);
        let rot = UnitQuaternion::from_scaled_axis(w * h) * root.rotation;
        root.rotation = UnitQuaternion::new_normalize(rot.into_inner());
    }
    for (qj, vj) in q.iter_mut().zip(&v[tree.nroot..]) {
        *qj += h * vj;
    }
}

/// The strict ancestors of every DoF, nearest first, flattened (what the factorization walks;
/// a flat list avoids chasing `Option` parent links in the inner loops).
#[derive(Clone, Debug, Default)]
pub(crate) struct Ancestors {
    // The ancestors of DoF i are flat[off[i]..off[i + 1]] (the factorization indexes them
    // directly).
    pub(super) off: Vec<usize>,
    pub(super) flat: Vec<usize>,
}

impl Ancestors {
    pub(crate) fn new(parent: &[Option<usize>]) -> Ancestors {
        let mut off = vec![0];
        let mut flat = Vec::new();
        for p in parent {
            let mut j = *p;
            while let Some(jj) = j {
                flat.push(jj);
                j = parent[jj];
            }
            off.push(flat.len());
        }
        Ancestors { off, flat }
    }

    /// Number of DoFs.
    pub(crate) fn len(&self) -> usize {
        self.off.len() - 1
    }

    /// The ancestors of DoF `i`, nearest first.
    pub(crate) fn of(&self, i: usize) -> &[usize] {
        &self.flat[self.off[i]..self.off[i + 1]]
    }
}
