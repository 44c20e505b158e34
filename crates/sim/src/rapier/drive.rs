//! PD drive of one robot for one physics step (see [`crate::actuation`]).

use rapier3d::prelude::*;

use super::RobotSlot;
use crate::actuation::{PdCommand, implicit_torque, pd_command};

/// Index of the revolute coordinate (AngX) in a multibody joint's spatial coordinates.
const ANG_X: usize = 3;

/// Distance to a position limit (rad) below which the limit constraint is switched on, plus
/// the travel of `LIMIT_LOOKAHEAD_S` seconds at the current speed.
const LIMIT_MARGIN: f64 = 0.05;
const LIMIT_LOOKAHEAD_S: f64 = 0.02;

/// Reads each joint's state, picks implicit or saturated drive, and writes the joint springs,
/// dampers and (for saturated joints) explicit torques into the world. Joint-limit constraints
/// are only active near a limit: each active one costs a factorized-mass-matrix solve.
pub(crate) fn apply_pd(world: &mut PhysicsWorld, slot: &mut RobotSlot) {
    let Some(mb) = world.multibody_joints.get_multibody_mut(slot.multibody) else {
        return;
    };
    let act = slot.act.as_ref();
    let mut any_saturated = false;
    for j in 0..slot.joint_links.len() {
        let dof = slot.joint_dofs[j];
        let link_id = slot.joint_links[j];
        let qd = mb.generalized_velocity()[dof] as f64;
        let Some(link) = mb.link_mut(link_id) else {
            continue;
        };
        let q = link.joint.coords()[ANG_X] as f64;
        if slot.joint_limits {
            let spec = &slot.model.joints[j];
            let margin = LIMIT_MARGIN + qd.abs() * LIMIT_LOOKAHEAD_S;
            let near = q - spec.lower < margin || spec.upper - q < margin;
            link.joint.data.limit_axes.set(JointAxesMask::ANG_X, near);
        }
        let cmd = pd_command(act.kp[j], act.kd[j], act.effort[j], slot.targets[j], q, qd);
        let damping = match cmd {
            PdCommand::Implicit { kp, kd, target } => {
                link.joint.set_spring(ANG_X, kp as f32, target as f32);
                kd + act.damping[j]
            }
            PdCommand::Saturated(_) => {
                link.joint.set_spring(ANG_X, 0.0, 0.0);
                any_saturated = true;
                act.damping[j]
            }
        };
        mb.damping_mut()[dof] = damping as f32;
        slot.commands[j] = cmd;
        slot.q0[j] = q;
    }
    if any_saturated || slot.explicit_torques {
        apply_explicit_torques(world, slot);
    }
    slot.explicit_torques = any_saturated;
}

/// Saturated joints get a constant torque: +τ·axis on the child, −τ·axis on the parent, which
/// is exactly a generalized force τ on that joint's coordinate.
fn apply_explicit_torques(world: &mut PhysicsWorld, slot: &RobotSlot) {
    for &b in &slot.bodies {
        if let Some(rb) = world.bodies.get_mut(b) {
            rb.reset_torques(false);
        }
    }
    for (j, joint) in slot.model.joints.iter().enumerate() {
        let PdCommand::Saturated(tau) = slot.commands[j] else {
            continue;
        };
        let child = slot.bodies[joint.child];
        let parent = slot.bodies[joint.parent];
        let Some(child_rb) = world.bodies.get(child) else {
            continue;
        };
        let axis = super::convert::vec_to_rapier(&joint.axis.into_inner());
        let torque = (child_rb.rotation() * axis) * tau as f32;
        if let Some(rb) = world.bodies.get_mut(child) {
            rb.add_torque(torque, false);
        }
        if let Some(rb) = world.bodies.get_mut(parent) {
            rb.add_torque(-torque, false);
        }
    }
}

/// Torques applied during the physics step just taken (substep length `h`).
pub(crate) fn applied_torques(world: &PhysicsWorld, slot: &RobotSlot, h: f64) -> Vec<f64> {
    let Some(mb) = world.multibody_joints.get_multibody(slot.multibody) else {
        return vec![0.0; slot.commands.len()];
    };
    let v = mb.generalized_velocity();
    (0..slot.commands.len())
        .map(|j| {
            implicit_torque(
                slot.commands[j],
                h,
                slot.q0[j],
                v[slot.joint_dofs[j]] as f64,
            )
        })
        .collect()
}
