//! Analytic keypoint Jacobians against central finite differences, and FK consistency.

mod common;

use common::{finite_difference, random_q, random_root};
use interplay_robot::{KeypointSet, ROOT_DOF, Robot, RobotModel};
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[test]
fn h1_keypoint_jacobian_matches_central_differences() {
    let robot = Robot::h1();
    let model = &robot.model;
    let kps = robot.keypoints();
    assert_eq!(kps.len(), 25);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..10 {
        let root = random_root(&mut rng, 1.0);
        let q = random_q(model, &mut rng);
        let analytic = model.keypoint_jacobian(kps, &root, &q).expect("jacobian");
        assert_eq!(analytic.shape(), (75, 25));
        let numeric = finite_difference(model, kps, &root, &q);
        let err = (&analytic - &numeric).amax();
        assert!(err < 1e-7, "max |analytic - numeric| = {err}");
    }
}

#[test]
fn jacobian_has_expected_sparsity() {
    // A left-hand keypoint does not move with leg or right-arm joints.
    let robot = Robot::h1();
    let model = &robot.model;
    let kps = robot.keypoints();
    let hand = kps.index("left_hand_link").expect("hand");
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let q = random_q(model, &mut rng);
    let jac = model
        .keypoint_jacobian(kps, &random_root(&mut rng, 1.0), &q)
        .expect("jacobian");
    for name in [
        "left_knee_joint",
        "right_elbow_joint",
        "right_hip_yaw_joint",
    ] {
        let col = ROOT_DOF + model.dof_index(name).expect("joint");
        assert_eq!(jac.fixed_view::<3, 1>(3 * hand, col).amax(), 0.0, "{name}");
    }
    let elbow = ROOT_DOF + model.dof_index("left_elbow_joint").expect("joint");
    assert!(jac.fixed_view::<3, 1>(3 * hand, elbow).amax() > 0.1);
}

const CHAIN_URDF: &str = r#"<robot name="chain">
  <link name="base"/>
  <link name="slider"/>
  <link name="arm"/>
  <link name="tip"/>
  <joint name="slide" type="prismatic">
    <parent link="base"/><child link="slider"/>
    <origin xyz="0.1 0 0.2" rpy="0.3 -0.2 0.1"/><axis xyz="0 1 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
  <joint name="spin" type="continuous">
    <parent link="slider"/><child link="arm"/>
    <origin xyz="0 0 0.3"/><axis xyz="1 0 0"/>
  </joint>
  <joint name="weld" type="fixed">
    <parent link="arm"/><child link="tip"/>
    <origin xyz="0 0.5 0" rpy="0 0.4 0"/>
  </joint>
</robot>"#;

#[test]
fn prismatic_continuous_fixed_chain_jacobian_matches_differences() {
    let model = RobotModel::from_urdf_str(CHAIN_URDF, "chain.urdf").expect("parse");
    assert_eq!(model.dof(), 2);
    let mut kps = KeypointSet::links(&model);
    kps.points[3].offset = Vector3::new(0.1, -0.2, 0.3);
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for _ in 0..5 {
        let root = random_root(&mut rng, 1.0);
        let q = [rng.random_range(-1.0..1.0), rng.random_range(-6.0..6.0)];
        let analytic = model.keypoint_jacobian(&kps, &root, &q).expect("jacobian");
        let numeric = finite_difference(&model, &kps, &root, &q);
        assert!((&analytic - &numeric).amax() < 1e-7);
    }
}

#[test]
fn prismatic_and_fixed_fk_by_hand() {
    let model = RobotModel::from_urdf_str(CHAIN_URDF, "chain.urdf").expect("parse");
    let poses = model.fk(&Isometry3::identity(), &[0.5, 0.0]).expect("fk");
    // slider = origin * translation(0.5 * unit(0,1,1)) in the rotated joint frame.
    let r = UnitQuaternion::from_euler_angles(0.3, -0.2, 0.1);
    let slide = r * (Vector3::new(0.0, 1.0, 1.0).normalize() * 0.5);
    let want = Vector3::new(0.1, 0.0, 0.2) + slide;
    assert!((poses[1].translation.vector - want).amax() < 1e-12);
    let tip = want + r * Vector3::new(0.0, 0.5, 0.3);
    assert!((poses[3].translation.vector - tip).amax() < 1e-12);
}

#[test]
fn fk_batch_equals_per_frame_fk_and_reuses_buffer() {
    let model = RobotModel::h1();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let roots: Vec<_> = (0..4).map(|_| random_root(&mut rng, 1.0)).collect();
    let qs: Vec<f64> = (0..4).flat_map(|_| random_q(&model, &mut rng)).collect();
    let mut out = Vec::new();
    model.fk_batch(&roots, &qs, &mut out).expect("batch");
    let ptr = out.as_ptr();
    model.fk_batch(&roots, &qs, &mut out).expect("batch again");
    assert_eq!(ptr, out.as_ptr(), "buffer reallocated");
    let nl = model.links.len();
    for (f, root) in roots.iter().enumerate() {
        let single = model.fk(root, &qs[f * 19..(f + 1) * 19]).expect("fk");
        assert_eq!(&out[f * nl..(f + 1) * nl], single.as_slice());
    }
    assert!(model.fk_batch(&roots, &qs[1..], &mut out).is_err());
}

#[test]
fn fk_rejects_wrong_q_length() {
    let model = RobotModel::h1();
    let err = model.fk(&Isometry3::identity(), &[0.0; 3]).unwrap_err();
    assert!(
        err.to_string().contains("expected length 19, got 3"),
        "{err}"
    );
}

#[test]
fn hip_pitch_sign_swings_leg_backward() {
    // h1.md §2: +0.3 rad hip pitch swings the leg backward (foot moves to -x).
    let model = RobotModel::h1();
    let mut q = vec![0.0; 19];
    q[model.dof_index("left_hip_pitch_joint").expect("joint")] = 0.3;
    let poses = model.fk(&Isometry3::identity(), &q).expect("fk");
    let ankle = poses[model.link_index("left_ankle_link").expect("link")].translation;
    // rotation about +y by +0.3 maps (0,0,-0.8) to (-0.8 sin 0.3, 0, -0.8 cos 0.3)
    assert!((ankle.x - (0.039468 - 0.8 * 0.3f64.sin())).abs() < 1e-12);
    assert!((ankle.z - (-0.1742 - 0.8 * 0.3f64.cos())).abs() < 1e-12);
}
