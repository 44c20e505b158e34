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
