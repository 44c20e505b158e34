//! One robot of an articulated scene: its tree, state, PD drive and per-step free dynamics.

use std::sync::Arc;

use nalgebra::{Isometry3, Vector3};

use super::dynamics::{Factor, RneaWork, crba, ltdl, rnea};
use super::spatial::Inertia;
use super::tree::{Kinematics, Tree};
use crate::actuation::{Actuation, PdCommand, pd_command};
use crate::error::{SimError, check_vector};
use crate::spec::ArticulationSpec;
use crate::state::{LinkState, RobotState};

/// A robot's model, state and workspaces (cloned whole into snapshots).
#[derive(Clone, Debug)]
pub(crate) struct Robot {
    pub(crate) model: Arc<ArticulationSpec>,
    pub(crate) act: Arc<Actuation>,
    pub(crate) tree: Arc<Tree>,
    pub(crate) feet: Vec<usize>,
    /// Root link pose.
    pub(crate) root: Isometry3<f64>,
    /// Joint positions (model joint order).
    pub(crate) q: Vec<f64>,
    /// Generalized velocity (root DoFs, then joints).
    pub(crate) v: Vec<f64>,
    pub(crate) targets: Vec<f64>,
    pub(crate) commands: Vec<PdCommand>,
    /// Joint positions at the start of the current physics step.
    pub(crate) q0: Vec<f64>,
    /// Mean applied PD torques over the last step.
    pub(crate) torques: Vec<f64>,
    /// Last step's joint-limit impulses (lower, upper), for warm starting.
    pub(crate) limit_warm: Vec<[f64; 2]>,
    pub(crate) kin: Kinematics,
    /// M̃ = M + h D + h² K, factorized in place.
    pub(crate) mass: Vec<f64>,
    /// The factor of M̃, from which the solver takes the constraint responses M̃⁻¹ Jᵀ.
    pub(crate) factor: Factor,
    rhs: Vec<f64>,
    composite: Vec<Inertia>,
    rnea: RneaWork,
}

impl Robot {
    pub(crate) fn new(
        model: Arc<ArticulationSpec>,
        act: Arc<Actuation>,
        feet: Vec<usize>,
        fixed_base: bool,
    ) -> Robot {
        let tree = Arc::new(Tree::new(&model, fixed_base));
        let (nj, nv) = (model.joints.len(), tree.nv);
        Robot {
            targets: act.default_pos.clone(),
            q: act.default_pos.clone(),
            act,
            model,
            feet,
            root: Isometry3::identity(),
            v: vec![0.0; nv],
            commands: vec![PdCommand::Saturated(0.0); nj],
            q0: vec![0.0; nj],
            torques: vec![0.0; nj],
            limit_warm: vec![[0.0; 2]; nj],
            kin: Kinematics::default(),
            mass: vec![0.0; nv * nv],
            factor: Factor::default(),
            rhs: vec![0.0; nv],
            composite: Vec::new(),
            rnea: RneaWork::default(),
            tree,
        }
    }

    /// Forward kinematics at the current state (poses, subspaces, inertias, velocities).
    pub(crate) fn update_kinematics(&mut self) {
        self.kin.update(&self.tree, &self.root, &self.q);
        self.kin.velocities(&self.tree, &self.v);
    }

    /// Chooses each joint's drive, builds M̃ and the generalized force, factorizes M̃ and
    /// replaces `v` by the unconstrained end-of-step velocity. Returns false if M̃ is not
    /// positive definite (non-finite state). Needs [`Robot::update_kinematics`] first.
    pub(crate) fn free_velocity(&mut self, h: f64, g: &Vector3<f64>) -> bool {
        let tree = &*self.tree;
        let nv = tree.nv;
        crba(tree, &self.kin, &mut self.composite, &mut self.mass);
        rnea(
            tree,
            &self.kin,
            &self.v,
            None,
            g,
            &mut self.rnea,
            &mut self.rhs,
        );
        self.rhs.iter_mut().for_each(|c| *c = -*c);
        let act = &*self.act;
        for j in 0..self.q.len() {
            let d = tree.nroot + j;
            let (q, qd) = (self.q[j], self.v[d]);
            let cmd = pd_command(act.kp[j], act.kd[j], act.effort[j], self.targets[j], q, qd);
            let damping = act.damping[j];
            // Backward Euler on the spring and dampers: their h and h² terms join M.
            let (diag, force) = match cmd {
                PdCommand::Implicit { kp, kd, target } => (
                    h * (kd + damping) + h * h * kp,
                    kp * (target - q - h * qd) - (kd + damping) * qd,
                ),
                PdCommand::Saturated(tau) => (h * damping, tau - damping * qd),
            };
            self.mass[d * nv + d] += act.armature[j] + diag;
            self.rhs[d] += force;
            self.commands[j] = cmd;
            self.q0[j] = q;
        }
        if !ltdl(&tree.anc, &mut self.mass) {
            return false;
        }
        self.factor.gather(&tree.anc, &self.mass);
        self.factor.solve(&tree.anc, &mut self.rhs);
        for (v, a) in self.v.iter_mut().zip(&self.rhs) {
            *v += h * a;
        }
        true
    }

    pub(crate) fn state(&self) -> RobotState {
        let nroot = self.tree.nroot;
        let (lin, ang) = if nroot == 6 {
            (
                Vector3::new(self.v[0], self.v[1], self.v[2]),
                Vector3::new(self.v[3], self.v[4], self.v[5]),
            )
        } else {
            (Vector3::zeros(), Vector3::zeros())
        };
        RobotState {
            root_pose: self.root,
            root_linvel: lin,
            root_angvel: ang,
            joint_pos: self.q.clone(),
            joint_vel: self.v[nroot..].to_vec(),
        }
    }

    /// Writes the state (a fixed base keeps zero root velocity); checks lengths and values.
    pub(crate) fn set_state(&mut self, s: &RobotState) -> Result<(), SimError> {
        let n = self.q.len();
        check_vector("state.joint_pos", &s.joint_pos, n)?;
        check_vector("state.joint_vel", &s.joint_vel, n)?;
        let t = s.root_pose.translation.vector;
        let q = s.root_pose.rotation.quaternion();
        check_vector("state.root_pose", &[t.x, t.y, t.z, q.w, q.i, q.j, q.k], 7)?;
        check_vector("state.root_linvel", s.root_linvel.as_slice(), 3)?;
        check_vector("state.root_angvel", s.root_angvel.as_slice(), 3)?;
        self.root = s.root_pose;
        self.q.copy_from_slice(&s.joint_pos);
        let nroot = self.tree.nroot;
        if nroot == 6 {
            self.v[..3].copy_from_slice(s.root_linvel.as_slice());
            self.v[3..6].copy_from_slice(s.root_angvel.as_slice());
        }
        self.v[nroot..].copy_from_slice(&s.joint_vel);
        Ok(())
    }

    /// Link poses and origin velocities at the current state.
    pub(crate) fn link_states(&self) -> Vec<LinkState> {
        let mut kin = Kinematics::default();
        kin.update(&self.tree, &self.root, &self.q);
        kin.velocities(&self.tree, &self.v);
        kin.poses
            .iter()
            .zip(&kin.vel)
            .map(|(pose, vel)| LinkState {
                pose: *pose,
                linvel: vel.point_velocity(&pose.translation.vector),
                angvel: vel.w,
            })
            .collect()
    }
}

impl Robot {
    /// M(q) at the current configuration (no armature, no PD terms), dense.
    pub(crate) fn mass_matrix(&self) -> nalgebra::DMatrix<f64> {
        let mut kin = Kinematics::default();
        kin.update(&self.tree, &self.root, &self.q);
        let nv = self.tree.nv;
        let mut m = vec![0.0; nv * nv];
        crba(&self.tree, &kin, &mut Vec::new(), &mut m);
        nalgebra::DMatrix::from_row_slice(nv, nv, &m)
    }

    /// τ = M(q) qdd + c(q, v) under gravity `g` (RNEA; no PD, armature, damping or contacts).
    pub(crate) fn inverse_dynamics(&self, qdd: &[f64], g: &Vector3<f64>) -> Vec<f64> {
        let mut kin = Kinematics::default();
        kin.update(&self.tree, &self.root, &self.q);
        kin.velocities(&self.tree, &self.v);
        let mut tau = vec![0.0; self.tree.nv];
        rnea(
            &self.tree,
            &kin,
            &self.v,
            Some(qdd),
            g,
            &mut RneaWork::default(),
            &mut tau,
        );
        tau
    }
}
