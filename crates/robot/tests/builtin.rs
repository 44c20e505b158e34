//! The built-in robot registry and the robot-config keys that make a robot data: per-joint
//! armature and action scale, the SMPL part → link table, the env's keypoint sets.

#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may panic

use interplay_robot::{
    BUILTIN, H1_CONFIG_YAML, Robot, RobotConfig, RobotError, RobotModel, RobotTarget,
    SMPL_JOINT_NAMES, builtin_names,
};

#[test]
fn every_builtin_robot_loads_with_everything_the_pipeline_reads() {
    assert_eq!(builtin_names(), ["h1", "g1"]);
    for r in BUILTIN {
        let robot = Robot::builtin(r.name).expect(r.name);
        assert_eq!(robot.config.name, r.name);
        let res = robot.resolved();
        assert_eq!(
            res.smpl_part_links.len(),
            SMPL_JOINT_NAMES.len(),
            "{}",
            r.name
        );
        let sets = robot.config.body_sets.as_ref().expect("body_sets");
        assert!(
            sets.lower.iter().all(|l| sets.tracked.contains(l)),
            "{}",
            r.name
        );
        assert!(
            !res.smpl_pairs.is_empty() && !res.feet.is_empty(),
            "{}",
            r.name
        );
        assert!(res.direct_copy_pairs.len() >= 11, "{}", r.name);
        assert_eq!(res.action_scale.len(), robot.model.dof());
    }
}

#[test]
fn an_unknown_name_lists_the_known_ones() {
    let err = Robot::builtin("t800").expect_err("unknown");
    assert!(matches!(err, RobotError::UnknownBuiltin { .. }), "{err}");
    assert!(err.to_string().contains("`t800`") && err.to_string().contains("h1, g1"));
    let err = RobotTarget::resolve("t800").expect_err("unknown target");
    assert!(err.to_string().contains("unknown robot 't800'"), "{err}");
    assert!(RobotTarget::names_a_robot("g1") && !RobotTarget::names_a_robot("t800"));
}

#[test]
fn the_h1_part_table_is_the_one_contact_masks_used() {
    // The table that lived in code before it moved to h1.yaml (SMPL order).
    let expected = [
        "pelvis",
        "left_hip_pitch_link",
        "right_hip_pitch_link",
        "torso_link",
        "left_knee_link",
        "right_knee_link",
        "torso_link",
        "left_ankle_link",
        "right_ankle_link",
        "torso_link",
        "left_ankle_link",
        "right_ankle_link",
        "torso_link",
        "torso_link",
        "torso_link",
        "torso_link",
        "left_shoulder_yaw_link",
        "right_shoulder_yaw_link",
        "left_elbow_link",
        "right_elbow_link",
        "left_elbow_link",
        "right_elbow_link",
        "left_elbow_link",
        "right_elbow_link",
    ];
    let robot = Robot::h1();
    let got: Vec<&str> = robot
        .resolved()
        .smpl_part_links
        .iter()
        .map(|&l| robot.model.links[l].name.as_str())
        .collect();
    assert_eq!(got, expected);
}

#[test]
fn h1_joints_without_their_own_armature_or_scale_take_the_configs() {
    let res = Robot::h1().resolved().clone();
    assert!(res.armature.iter().all(|&a| a == 0.1));
    assert!(res.action_scale.iter().all(|&s| s == 0.25));
    // One joint's own values replace the global ones for that joint only.
    let text = H1_CONFIG_YAML.replacen(
        "left_knee_joint: {default_pos: 0.79, kp: 200.0, kd: 5.0}",
        "left_knee_joint: {default_pos: 0.79, kp: 200.0, kd: 5.0, armature: 0.03, action_scale: 0.5}",
        1,
    );
    let robot = Robot::new(
        RobotModel::h1(),
        RobotConfig::from_yaml_str(&text, "h1.yaml").unwrap(),
    )
    .unwrap();
    let knee = robot.model.dof_index("left_knee_joint").unwrap();
    let res = robot.resolved();
    assert_eq!((res.armature[knee], res.action_scale[knee]), (0.03, 0.5));
    assert_eq!(
        (res.armature[knee - 1], res.action_scale[knee - 1]),
        (0.1, 0.25)
    );
}

fn error_of(from: &str, to: &str) -> (String, usize) {
    assert!(H1_CONFIG_YAML.contains(from), "fixture `{from}`");
    let text = H1_CONFIG_YAML.replacen(from, to, 1);
    let err = RobotConfig::from_yaml_str(&text, "my.yaml")
        .and_then(|c| c.resolve(&RobotModel::h1()))
        .expect_err("must fail");
    let line = match &err {
        RobotError::ConfigInvalid { line, .. } => *line,
        other => panic!("not a config error: {other}"),
    };
    (err.to_string(), line)
}

#[test]
fn bad_robot_data_is_named_with_key_and_line() {
    let line_of = |needle: &str| {
        1 + H1_CONFIG_YAML
            .lines()
            .position(|l| l.contains(needle))
            .unwrap()
    };
    let (msg, line) = error_of("  L_Elbow: left_elbow_link", "  L_Elbow: left_elbw_link");
    assert!(
        msg.contains("smpl_part_links.L_Elbow") && msg.contains("left_elbw_link"),
        "{msg}"
    );
    assert_eq!(line, line_of("  L_Elbow: left_elbow_link"));

    let (msg, _) = error_of("  R_Hand: right_elbow_link\n", "");
    assert!(msg.contains("'R_Hand' has no link"), "{msg}");

    let (msg, _) = error_of("  Pelvis: pelvis", "  Pelvis: pelvis\n  Tail: pelvis");
    assert!(msg.contains("unknown SMPL joint 'Tail'"), "{msg}");

    let (msg, line) = error_of(
        "  vr: [left_hand_link, right_hand_link, head_link]",
        "  vr: [left_hand_link, right_hand_link, hed_link]",
    );
    assert!(
        msg.contains("body_sets.vr") && msg.contains("'hed_link'"),
        "{msg}"
    );
    assert_eq!(line, line_of("  vr: [left_hand_link"));

    let (msg, line) = error_of(
        "{name: right_toe_link, parent: right_ankle_link,",
        "{name: right_toe_link, parent: right_ankl_link,",
    );
    assert!(msg.contains("extended_keypoints.right_toe_link"), "{msg}");
    assert_eq!(line, line_of("{name: right_toe_link, parent"));

    for (bad, says) in [
        ("armature: -0.1", "armature -0.1 must be finite and >= 0"),
        ("action_scale: 0.0", "action_scale 0 must be finite and > 0"),
    ] {
        let (msg, _) = error_of(
            "left_knee_joint: {default_pos: 0.79, kp: 200.0, kd: 5.0}",
            &format!("left_knee_joint: {{default_pos: 0.79, kp: 200.0, kd: 5.0, {bad}}}"),
        );
        assert!(
            msg.contains("joints.left_knee_joint") && msg.contains(says),
            "{msg}"
        );
    }
}
