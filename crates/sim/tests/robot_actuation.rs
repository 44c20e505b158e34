//! A robot config's per-joint tables reach the simulator's actuation: each G1 joint's own
//! armature and action scale (BeyondMimic's 0.25 · effort / kp), the H1's global ones.

#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may panic

use interplay_robot::Robot;
use interplay_sim::{Actuation, ActuationTables, ArticulationSpec};

fn actuation(robot: &Robot) -> (ArticulationSpec, Actuation) {
    let spec = ArticulationSpec::from_robot(robot).unwrap();
    let act = Actuation::from_tables(&spec, &ActuationTables::from_robot(robot)).unwrap();
    (spec, act)
}

#[test]
fn g1_targets_use_each_joints_scale() {
    let robot = Robot::builtin("g1").unwrap();
    let (spec, act) = actuation(&robot);
    let mut targets = vec![0.0; spec.joints.len()];
    act.targets_from_action(&vec![1.0; spec.joints.len()], &mut targets)
        .unwrap();
    for (j, joint) in spec.joints.iter().enumerate() {
        let cfg = &robot.config.joints[&joint.name];
        // Recomputed from the published numbers: kp = armature ω², scale = 0.25 effort / kp.
        let armature = cfg.armature.unwrap();
        let omega = 2.0 * std::f64::consts::PI * 10.0;
        let scale = 0.25 * joint.effort / (armature * omega * omega);
        assert!(
            (targets[j] - (cfg.default_pos + scale)).abs() < 1e-9,
            "{}",
            joint.name
        );
        assert_eq!(act.armature[j], armature, "{}", joint.name);
    }
    // The wrists' 5 N m motors get about a sixth of the shoulders' scale.
    let idx = |n: &str| spec.joints.iter().position(|j| j.name == n).unwrap();
    let ratio = act.action_scale[idx("left_wrist_yaw_joint")]
        / act.action_scale[idx("left_shoulder_pitch_joint")];
    assert!(
        (ratio - 0.0745008703252 / 0.438577313898).abs() < 1e-9,
        "{ratio}"
    );
}

#[test]
fn h1_keeps_one_scale_and_armature() {
    let (_, act) = actuation(&Robot::h1());
    assert!(act.action_scale.iter().all(|&s| s == 0.25));
    assert!(act.armature.iter().all(|&a| a == 0.1));
    assert!(act.damping.iter().all(|&d| d == 1.0));
}
