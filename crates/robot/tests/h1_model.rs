//! The embedded H1 model against the published facts (reference h1.md §2–§6).

use approx::assert_relative_eq;
use interplay_robot::{H1_JOINT_NAMES, JointKind, RobotModel};
use nalgebra::{Isometry3, Vector3};

fn zero_pose_positions() -> (RobotModel, Vec<Vector3<f64>>) {
    let model = RobotModel::h1();
    let root = Isometry3::translation(0.0, 0.0, 1.06);
    let poses = model.fk(&root, &vec![0.0; model.dof()]).expect("fk");
    let positions = poses.iter().map(|p| p.translation.vector).collect();
    (model, positions)
}

fn position_of(model: &RobotModel, positions: &[Vector3<f64>], link: &str) -> Vector3<f64> {
    positions[model.link_index(link).expect(link)]
}

/// h1.md §6, left side (right = y negated). The table prints 5-6 decimals; entries whose
/// printed value is exact are checked to 1e-6 m, the two shoulder-roll-chain entries that the
/// table rounds are checked to the printed precision (5e-6 m) here and exactly below.
const ZERO_POSE_TABLE: &[(&str, [f64; 3])] = &[
    ("pelvis", [0.0, 0.0, 1.06]),
    ("torso_link", [0.0, 0.0, 1.06]),
    ("hip_yaw_link", [0.0, 0.0875, 0.8858]),
    ("hip_roll_link", [0.039468, 0.0875, 0.8858]),
    ("hip_pitch_link", [0.039468, 0.20286, 0.8858]),
    ("knee_link", [0.039468, 0.20286, 0.4858]),
    ("ankle_link", [0.039468, 0.20286, 0.0858]),
    ("shoulder_pitch_link", [0.0055, 0.15535, 1.48999]),
    ("shoulder_roll_link", [0.0, 0.21353, 1.49891]),
    ("shoulder_yaw_link", [0.0, 0.21353, 1.36461]),
    ("elbow_link", [0.0185, 0.21353, 1.16661]),
];

#[test]
fn zero_pose_fk_matches_reference_table() {
    let (model, positions) = zero_pose_positions();
    for &(name, [x, y, z]) in ZERO_POSE_TABLE {
        let rounded_in_table = name.starts_with("shoulder_roll")
            || name.starts_with("shoulder_yaw")
            || name.starts_with("elbow");
        let tol = if rounded_in_table { 5e-6 } else { 1e-6 };
        let sides: &[(&str, f64)] = if name == "pelvis" || name == "torso_link" {
            &[("", 1.0)]
        } else {
            &[("left_", 1.0), ("right_", -1.0)]
        };
        for &(prefix, sign) in sides {
            let link = format!("{prefix}{name}");
            let got = position_of(&model, &positions, &link);
            let want = Vector3::new(x, sign * y, z);
            assert!(
                (got - want).amax() < tol,
                "{link}: got {got:?}, want {want:?}"
            );
        }
    }
}

#[test]
fn shoulder_roll_position_matches_hand_computation() {
    // roll = pitch_origin + Rx(25°) * roll_offset; hand-computed with the exact angle 0.43633.
    let (c, s) = (0.43633f64.cos(), 0.43633f64.sin());
    let want_y = 0.15535 + 0.0565 * c + 0.0165 * s;
    let want_z = 1.06 + 0.42999 + 0.0565 * s - 0.0165 * c;
    let (model, positions) = zero_pose_positions();
    for (side, sign) in [("left", 1.0), ("right", -1.0)] {
        let p = position_of(&model, &positions, &format!("{side}_shoulder_roll_link"));
        assert!((p - Vector3::new(0.0, sign * want_y, want_z)).amax() < 1e-12);
        let e = position_of(&model, &positions, &format!("{side}_elbow_link"));
        let want = Vector3::new(0.0185, sign * want_y, want_z - 0.1343 - 0.198);
        assert!((e - want).amax() < 1e-12, "{side} elbow {e:?}");
    }
}

#[test]
fn shoulder_frames_are_world_aligned_at_zero_pose() {
    let model = RobotModel::h1();
    let poses = model
        .fk(&Isometry3::identity(), &vec![0.0; model.dof()])
        .expect("fk");
    for side in ["left", "right"] {
        for link in ["shoulder_roll_link", "shoulder_yaw_link", "elbow_link"] {
            let i = model.link_index(&format!("{side}_{link}")).expect("link");
            assert!(poses[i].rotation.angle() < 1e-9, "{side}_{link}");
        }
        let pitch = model
            .link_index(&format!("{side}_shoulder_pitch_link"))
            .expect("link");
        assert_relative_eq!(poses[pitch].rotation.angle(), 0.43633, epsilon = 1e-9);
    }
}

#[test]
fn counts_and_total_mass() {
    let model = RobotModel::h1();
    assert_eq!(model.name, "h1");
    assert_eq!(model.links.len(), 20);
    assert_eq!(model.joints.len(), 19);
    assert_eq!(model.dof(), 19);
    assert!(model.joints.iter().all(|j| j.kind == JointKind::Revolute));
    assert!((model.total_mass() - 51.437).abs() < 0.01);
    assert_relative_eq!(model.total_mass(), 51.437, epsilon = 1e-9);
}

#[test]
fn joint_order_is_mjcf_depth_first_by_name() {
    let model = RobotModel::h1();
    assert_eq!(model.dof_names(), H1_JOINT_NAMES.to_vec());
    for (i, name) in H1_JOINT_NAMES.iter().enumerate() {
        assert_eq!(model.dof_index(name), Some(i));
        // link i + 1 is the child of joint i: links follow the MJCF body order.
        let child = model.joints[i].child_link;
        assert_eq!(child, i + 1, "{name}");
        assert_eq!(model.links[child].name, name.replace("_joint", "_link"));
    }
    assert_eq!(model.links[0].name, "pelvis");
}
