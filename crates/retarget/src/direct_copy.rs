//! ExBody-style direct copy (`humanoid_anchors.md` §6.1): copy each mapped human joint's
//! global rotation, relative to the robot-aligned rest pose, onto the robot link it drives,
//! and project it onto the robot's joint axes.
//!
//! For SMPL joint `j` with world rotation `G_j` and rest-aligned rotation `G⁰_j` (the PHC
//! rest-pose modifier, which matches H1's zero pose), the robot link `l` mapped from `j` gets
//! the target world rotation `T_l = G_j G⁰_jᵀ R⁰_l` (`R⁰_l`: the link's rotation at q = 0 with
//! an identity root). The root orientation is `T_pelvis`; the joint angles solve
//! `min_q Σ_l ‖log(T_l R_l(q)ᵀ)‖²` by damped Gauss–Newton (columns = the joints' world axes),
//! clamped to the limits, warm-started from the previous frame. 3-DoF human joints thus map
//! to the robot's yaw/roll/pitch chains and 1-DoF joints (knees, elbows, ankles, torso) get
//! the least-squares angle about their axis. Root position = human pelvis; the motion is then
//! grounded on its lowest collision point over all frames (ExBody).

use crate::collide::CollisionSet;
use crate::error::{Result, RetargetError};
use crate::motion_fit::RobotMotion;
use crate::shape_fit::{chain_axis_angles, posed_joints, rest_modifier};
use interplay_human::BodyModel;
use interplay_human::clip::PersonMotion;
use interplay_robot::{Robot, RobotModel};
use nalgebra::{DMatrix, DVector, Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};

type V3 = Vector3<f64>;

/// Gauss–Newton iterations per frame.
const ITERATIONS: usize = 12;

fn global_rotations(body: &dyn BodyModel, rest: &[V3], rots: &[V3]) -> Vec<Matrix3<f64>> {
    chain_axis_angles(body, rest, rots).0
}

/// Retargets one person onto `robot` by direct rotation copy of its config's
/// `direct_copy_pairs`.
pub fn direct_copy(
    robot: &Robot,
    shapes: &CollisionSet,
    body: &dyn BodyModel,
    person: &PersonMotion,
) -> Result<RobotMotion> {
    let model = &robot.model;
    let links = &robot.resolved().direct_copy_pairs;
    if links.is_empty() {
        return Err(RetargetError::param(
            "robot.direct_copy_pairs",
            format!(
                "robot `{}` has no direct_copy_pairs in its config (the links whose rotations copy SMPL joints)",
                robot.config.name
            ),
        ));
    }
    let dof = model.dof();
    let zero = model.fk(&Isometry3::identity(), &vec![0.0; dof])?;
    let rest = body.rest_joints(&person.betas);
    let rest_aligned = global_rotations(body, &rest, &rest_modifier());
    let mut q = vec![0.0; dof];
    let mut out = RobotMotion::default();
    for frame in &person.frames {
        let g = global_rotations(body, &rest, &frame.rotations());
        let delta = |j: usize| g[j] * rest_aligned[j].transpose();
        let root_rot = UnitQuaternion::from_matrix(&delta(0));
        let targets: Vec<(usize, UnitQuaternion<f64>)> = links
            .iter()
            .map(|&(l, j)| (l, UnitQuaternion::from_matrix(&delta(j)) * zero[l].rotation))
            .collect();
        let pelvis = posed_joints(body, &rest, &frame.rotations())[0] + frame.trans;
        let root = Isometry3::from_parts(Translation3::from(pelvis), root_rot);
        solve_frame(model, &root, &targets, &mut q)?;
        out.root_pos.push(pelvis);
        out.root_rot.push(root_rot);
        out.q.extend_from_slice(&q);
    }
    ground_over_motion(model, shapes, &mut out)?;
    Ok(out)
}

/// Damped Gauss–Newton on the link orientation residuals, in place on `q`.
fn solve_frame(
    model: &RobotModel,
    root: &Isometry3<f64>,
    targets: &[(usize, UnitQuaternion<f64>)],
    q: &mut [f64],
) -> Result<()> {
    let dof = model.dof();
    let mut jac = DMatrix::zeros(3 * targets.len(), dof);
    let mut res = DVector::zeros(3 * targets.len());
    for _ in 0..ITERATIONS {
        let poses = model.fk(root, q)?;
        jac.fill(0.0);
        for (k, (l, t)) in targets.iter().enumerate() {
            let err = (t * poses[*l].rotation.inverse()).scaled_axis();
            res.fixed_rows_mut::<3>(3 * k).copy_from(&err);
            for &d in model.chain(*l) {
                let joint = &model.joints[model.actuated_joints()[d]];
                let axis = poses[joint.child_link].rotation * joint.axis.into_inner();
                jac.fixed_view_mut::<3, 1>(3 * k, d).copy_from(&axis);
            }
        }
        let jt = jac.transpose();
        let lhs = &jt * &jac + DMatrix::identity(dof, dof) * 1e-3;
        let Some(step) = lhs.cholesky().map(|c| c.solve(&(&jt * &res))) else {
            break;
        };
        for (qi, s) in q.iter_mut().zip(step.iter()) {
            *qi += s;
        }
        model.clamp_to_limits(q);
        if step.norm() < 1e-9 {
            break;
        }
    }
    Ok(())
}

/// Lowers the motion so its lowest collision point over all frames is at z = 0.
fn ground_over_motion(
    model: &RobotModel,
    shapes: &CollisionSet,
    m: &mut RobotMotion,
) -> Result<()> {
    let dof = model.dof();
    let mut low = f64::INFINITY;
    for t in 0..m.frames() {
        let poses = model.fk(&m.root(t), m.q_at(t, dof))?;
        low = low.min(shapes.lowest_z(&poses));
    }
    if low.is_finite() {
        m.root_pos.iter_mut().for_each(|p| p.z -= low);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shape_fit::root_modifier;
    use interplay_human::{BodyPose, BuiltinBody};

    fn person(frames: Vec<BodyPose>) -> PersonMotion {
        PersonMotion {
            betas: vec![0.0; 8],
            frames,
        }
    }

    #[test]
    fn rest_aligned_pose_gives_zero_angles_and_copies_knee_and_hip() {
        let robot = Robot::h1();
        let model = &robot.model;
        let shapes = CollisionSet::of_model(model);
        let body = BuiltinBody::shared();
        let m = rest_modifier();
        let mut aligned = BodyPose::rest();
        aligned.root_orient = m[0];
        aligned.body.copy_from_slice(&m[1..22]);
        aligned.trans = V3::new(0.0, 0.0, 1.0);
        // Knee flexion: SMPL knee bends about its local +x (rest frame, left = +x), which is
        // the robot's +y (pitch) after the root change; hip pitch likewise.
        let mut bent = aligned.clone();
        bent.body[3] = V3::new(0.6, 0.0, 0.0); // L_Knee (joint 4)
        bent.body[0] = V3::new(-0.4, 0.0, 0.0); // L_Hip (joint 1)
        let motion =
            direct_copy(&robot, &shapes, body, &person(vec![aligned, bent])).expect("copy");
        let dof = model.dof();
        assert!(
            motion.q_at(0, dof).iter().all(|q| q.abs() < 1e-6),
            "{:?}",
            motion.q_at(0, dof)
        );
        assert!(motion.root_rot[0].angle() < 1e-9);
        let knee = model.dof_index("left_knee_joint").expect("knee");
        let hip = model.dof_index("left_hip_pitch_joint").expect("hip");
        let q1 = motion.q_at(1, dof);
        assert!((q1[knee] - 0.6).abs() < 1e-4, "knee {}", q1[knee]);
        assert!((q1[hip] + 0.4).abs() < 1e-4, "hip {}", q1[hip]);
        assert!(root_modifier().angle() > 0.0);
    }
}
