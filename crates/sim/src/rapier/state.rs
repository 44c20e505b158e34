//! Reading and writing robot state in the rapier world.

use nalgebra::Vector3;
use rapier3d::prelude::*;

use super::RobotSlot;
use super::convert::{pose_from_rapier, pose_to_rapier, vec_from_rapier, vec_to_rapier};
use crate::error::{SimError, check_vector};
use crate::state::{LinkState, RobotState};

const ANG_X: usize = 3;

fn multibody<'a>(world: &'a PhysicsWorld, slot: &RobotSlot) -> Result<&'a Multibody, SimError> {
    world
        .multibody_joints
        .get_multibody(slot.multibody)
        .ok_or_else(|| SimError::SnapshotMismatch("robot multibody missing".into()))
}

fn body(world: &PhysicsWorld, h: RigidBodyHandle) -> Result<&RigidBody, SimError> {
    world
        .bodies
        .get(h)
        .ok_or_else(|| SimError::SnapshotMismatch("robot body missing".into()))
}

/// Root pose/velocity and joint positions/velocities.
pub(crate) fn robot_state(world: &PhysicsWorld, slot: &RobotSlot) -> Result<RobotState, SimError> {
    let mb = multibody(world, slot)?;
    let links = link_states(world, slot)?;
    let v = mb.generalized_velocity();
    let joint_pos = slot
        .joint_links
        .iter()
        .map(|&l| {
            mb.link(l)
                .map_or(f64::NAN, |k| k.joint.coords()[ANG_X] as f64)
        })
        .collect();
    let joint_vel = slot.joint_dofs.iter().map(|&d| v[d] as f64).collect();
    Ok(RobotState {
        root_pose: links[0].pose,
        root_linvel: links[0].linvel,
        root_angvel: links[0].angvel,
        joint_pos,
        joint_vel,
    })
}

/// Every link's world pose and the velocity of its frame origin, from the multibody's body
/// Jacobians and generalized velocity (valid right after a step or a state write).
pub(crate) fn link_states(
    world: &PhysicsWorld,
    slot: &RobotSlot,
) -> Result<Vec<LinkState>, SimError> {
    let mb = multibody(world, slot)?;
    let qd = mb.generalized_velocity();
    let mut out = Vec::with_capacity(slot.bodies.len());
    for (i, (&b, &id)) in slot.bodies.iter().zip(&slot.link_ids).enumerate() {
        let rb = body(world, b)?;
        let twist = mb.body_jacobian(id) * qd; // [v_com; ω], world frame
        let v_com = Vector3::new(twist[0], twist[1], twist[2]).cast::<f64>();
        let w = Vector3::new(twist[3], twist[4], twist[5]).cast::<f64>();
        let mut pose = pose_from_rapier(rb.position());
        if i == 0 {
            pose *= slot.root_offset.inverse();
        }
        let com = vec_from_rapier(rb.center_of_mass());
        let linvel = v_com + w.cross(&(pose.translation.vector - com));
        out.push(LinkState {
            pose,
            linvel,
            angvel: w,
        });
    }
    Ok(out)
}

/// Writes root pose/velocity and joint positions/velocities, then re-runs forward kinematics.
pub(crate) fn set_robot_state(
    world: &mut PhysicsWorld,
    slot: &RobotSlot,
    s: &RobotState,
) -> Result<(), SimError> {
    let n = slot.joint_links.len();
    check_vector("state.joint_pos", &s.joint_pos, n)?;
    check_vector("state.joint_vel", &s.joint_vel, n)?;
    let root = s.root_pose.translation.vector;
    let q = s.root_pose.rotation.quaternion();
    let root_vals = [root.x, root.y, root.z, q.w, q.i, q.j, q.k];
    check_vector("state.root_pose", &root_vals, 7)?;
    check_vector("state.root_linvel", s.root_linvel.as_slice(), 3)?;
    check_vector("state.root_angvel", s.root_angvel.as_slice(), 3)?;

    let root_body = slot.bodies[0];
    world
        .bodies
        .get_mut(root_body)
        .ok_or_else(|| SimError::SnapshotMismatch("robot body missing".into()))?
        .set_position(pose_to_rapier(&(s.root_pose * slot.root_offset)), false);

    let PhysicsWorld {
        bodies,
        multibody_joints,
        ..
    } = world;
    let mb = multibody_joints
        .get_multibody_mut(slot.multibody)
        .ok_or_else(|| SimError::SnapshotMismatch("robot multibody missing".into()))?;
    let mut disp = vec![0.0f32; mb.ndofs()];
    for j in 0..n {
        let current = mb
            .link(slot.joint_links[j])
            .map_or(0.0, |l| l.joint.coords()[ANG_X]);
        disp[slot.joint_dofs[j]] = s.joint_pos[j] as f32 - current;
    }
    mb.apply_displacements(&disp);
    mb.forward_kinematics(bodies, true);
    mb.update_rigid_bodies(bodies, true);

    // The free root's linear coordinates are the velocity of the root's centre of mass.
    let com = bodies
        .get(root_body)
        .map(|rb| vec_from_rapier(rb.center_of_mass()))
        .unwrap_or(root);
    let v_com = s.root_linvel + s.root_angvel.cross(&(com - root));
    let mut v = mb.generalized_velocity_mut();
    if !slot.fixed_base {
        let (lin, ang) = (vec_to_rapier(&v_com), vec_to_rapier(&s.root_angvel));
        for k in 0..3 {
            v[k] = lin[k];
            v[3 + k] = ang[k];
        }
    }
    for j in 0..n {
        v[slot.joint_dofs[j]] = s.joint_vel[j] as f32;
    }
    // Recompute the body Jacobians so that link velocities read back consistently.
    mb.forward_kinematics(bodies, false);
    Ok(())
}

/// rapier's joint-space mass matrix Σ_links Jᵀ diag(m, I_world) J, built from the multibody's
/// own body Jacobians (f32) and each link's mass and inertia, then expressed in the articulated
/// backend's coordinates (root origin velocity, world angular velocity, joints in model order):
/// with u = T v the map from those to rapier's (root centre-of-mass velocity, ω, joint DoFs),
/// M = Tᵀ M_rapier T. Armature is left out. rapier fills in the bodies' mass properties (and so
/// the centre-of-mass points of its Jacobians) at the first step: call this after one.
pub(crate) fn mass_matrix(
    world: &PhysicsWorld,
    slot: &RobotSlot,
) -> Result<nalgebra::DMatrix<f64>, SimError> {
    let mb = multibody(world, slot)?;
    let n = mb.ndofs();
    let mut mr = nalgebra::DMatrix::<f64>::zeros(n, n);
    for (l, (&b, &id)) in slot.bodies.iter().zip(&slot.link_ids).enumerate() {
        let rb = body(world, b)?;
        let j = mb.body_jacobian(id).clone().cast::<f64>();
        let link = &slot.model.links[l];
        let rot = pose_from_rapier(rb.position())
            .rotation
            .to_rotation_matrix();
        let inertia = rot.matrix() * link.inertia * rot.matrix().transpose();
        let mut d = nalgebra::Matrix6::<f64>::zeros();
        d.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(nalgebra::Matrix3::identity() * link.mass));
        d.fixed_view_mut::<3, 3>(3, 3).copy_from(&inertia);
        mr += j.transpose() * d * &j;
    }
    let nj = slot.joint_dofs.len();
    let nroot = n - nj;
    let mut t = nalgebra::DMatrix::<f64>::zeros(n, n);
    if nroot == 6 {
        let links = link_states(world, slot)?;
        let root = body(world, slot.bodies[0])?;
        let r = vec_from_rapier(root.center_of_mass()) - links[0].pose.translation.vector;
        // v_com = v_origin + ω × r = v_origin − [r]× ω
        for k in 0..3 {
            t[(k, k)] = 1.0;
            t[(3 + k, 3 + k)] = 1.0;
        }
        let rx = r.cross_matrix();
        t.view_mut((0, 3), (3, 3)).copy_from(&(-rx));
    }
    for (j, &dof) in slot.joint_dofs.iter().enumerate() {
        t[(dof, nroot + j)] = 1.0;
    }
    Ok(t.transpose() * mr * t)
}
