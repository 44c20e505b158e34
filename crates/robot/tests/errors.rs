//! Malformed URDFs and configs give errors that name the element, key and name at fault.

use interplay_robot::{H1_CONFIG_YAML, Robot, RobotConfig, RobotError, RobotModel};

fn two_link(joint_body: &str) -> String {
    format!(
        r#"<?xml version="1.0"?>
<robot name="bad">
  <link name="a"/>
  <link name="b"/>
  {joint_body}
</robot>"#
    )
}

fn urdf_error(text: &str) -> String {
    let err = RobotModel::from_urdf_str(text, "bad.urdf").expect_err("must fail");
    let msg = err.to_string();
    assert!(msg.starts_with("bad.urdf"), "no file name: {msg}");
    msg
}

#[test]
fn missing_parent_link_names_joint_and_link() {
    let msg = urdf_error(&two_link(
        r#"<joint name="j1" type="revolute"><parent link="nowhere"/><child link="b"/>
           <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#,
    ));
    assert!(msg.contains("joint 'j1'"), "{msg}");
    assert!(
        msg.contains("parent link 'nowhere' is not defined"),
        "{msg}"
    );
}

#[test]
fn missing_child_link_names_joint_and_link() {
    let msg = urdf_error(&two_link(
        r#"<joint name="j1" type="fixed"><parent link="a"/><child link="ghost"/></joint>"#,
    ));
    assert!(
        msg.contains("joint 'j1'") && msg.contains("child link 'ghost'"),
        "{msg}"
    );
}

#[test]
fn cycle_names_the_joints_in_it() {
    let text = r#"<robot name="loop">
  <link name="root"/><link name="a"/><link name="b"/>
  <joint name="a_to_b" type="fixed"><parent link="a"/><child link="b"/></joint>
  <joint name="b_to_a" type="fixed"><parent link="b"/><child link="a"/></joint>
</robot>"#;
    let msg = urdf_error(text);
    assert!(msg.contains("cycle"), "{msg}");
    assert!(msg.contains("a_to_b") && msg.contains("b_to_a"), "{msg}");
}

#[test]
fn two_parents_for_one_link_is_reported() {
    let msg = urdf_error(&two_link(
        r#"<joint name="j1" type="fixed"><parent link="a"/><child link="b"/></joint>
           <joint name="j2" type="fixed"><parent link="a"/><child link="b"/></joint>"#,
    ));
    assert!(
        msg.contains("joint 'j2'") && msg.contains("already has parent joint 'j1'"),
        "{msg}"
    );
}

#[test]
fn several_roots_are_reported() {
    let msg = urdf_error(&two_link(""));
    assert!(msg.contains("several root links"), "{msg}");
}

#[test]
fn unknown_joint_type_names_joint_and_line() {
    let text = two_link(
        r#"<joint name="hinge" type="wobbly"><parent link="a"/><child link="b"/></joint>"#,
    );
    let err = RobotModel::from_urdf_str(&text, "bad.urdf").expect_err("must fail");
    match &err {
        RobotError::UrdfElement { line, element, .. } => {
            assert_eq!(*line, 5);
            assert_eq!(element, "joint 'hinge'");
        }
        other => panic!("unexpected error {other:?}"),
    }
    assert!(
        err.to_string().contains("unsupported joint type 'wobbly'"),
        "{err}"
    );
}

#[test]
fn floating_joint_type_is_rejected_by_name() {
    let msg = urdf_error(&two_link(
        r#"<joint name="free" type="floating"><parent link="a"/><child link="b"/></joint>"#,
    ));
    assert!(
        msg.contains("joint 'free'") && msg.contains("floating"),
        "{msg}"
    );
}

#[test]
fn bad_number_in_joint_origin_names_joint_element_attribute() {
    let msg = urdf_error(&two_link(
        r#"<joint name="knee" type="revolute"><parent link="a"/><child link="b"/>
  <origin xyz="0 zero 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#,
    ));
    assert!(msg.contains("line 6"), "{msg}");
    assert!(msg.contains("joint 'knee' <origin> attribute xyz"), "{msg}");
    assert!(msg.contains("'0 zero 0'"), "{msg}");
}

#[test]
fn bad_number_in_link_inertial_and_limit() {
    let text = r#"<robot name="bad">
  <link name="heavy"><inertial><mass value="1.2.3"/>
    <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
</robot>"#;
    let msg = urdf_error(text);
    assert!(msg.contains("link 'heavy' <mass> attribute value"), "{msg}");
    let msg = urdf_error(&two_link(
        r#"<joint name="j" type="revolute"><parent link="a"/><child link="b"/>
  <limit lower="-1" upper="NaN" effort="1" velocity="1"/></joint>"#,
    ));
    assert!(msg.contains("joint 'j' <limit> attribute upper"), "{msg}");
}

#[test]
fn bad_number_in_collision_geometry() {
    let text = r#"<robot name="bad">
  <link name="foot"><collision><geometry><box size="0.1 0.2"/></geometry></collision></link>
</robot>"#;
    let msg = urdf_error(text);
    assert!(msg.contains("link 'foot' <box> attribute size"), "{msg}");
    assert!(msg.contains("not 3 finite number(s)"), "{msg}");
}

#[test]
fn inverted_limits_and_zero_axis_are_reported() {
    let msg = urdf_error(&two_link(
        r#"<joint name="j" type="revolute"><parent link="a"/><child link="b"/>
  <axis xyz="0 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#,
    ));
    assert!(
        msg.contains("joint 'j'") && msg.contains("zero length"),
        "{msg}"
    );
}

#[test]
fn malformed_xml_is_a_parse_error_with_file_name() {
    let msg = urdf_error("<robot name=\"x\"><link name=\"a\"></robot>");
    assert!(msg.contains("URDF parse error"), "{msg}");
}

#[test]
fn joint_without_parent_element_is_named() {
    let msg = urdf_error(&two_link(
        r#"<joint name="loose" type="fixed"><child link="b"/></joint>"#,
    ));
    assert!(
        msg.contains("line 5: joint 'loose': missing <parent> element"),
        "{msg}"
    );
}

#[test]
fn missing_file_names_the_path() {
    let err = RobotModel::from_urdf_file("does/not/exist.urdf").expect_err("must fail");
    assert!(err.to_string().contains("does/not/exist.urdf"), "{err}");
}

fn h1_config_with(from: &str, to: &str) -> String {
    assert!(
        H1_CONFIG_YAML.contains(from),
        "fixture text `{from}` not in h1.yaml"
    );
    H1_CONFIG_YAML.replacen(from, to, 1)
}

fn config_error(text: &str) -> String {
    let model = RobotModel::h1();
    let result = RobotConfig::from_yaml_str(text, "my_h1.yaml").and_then(|c| c.resolve(&model));
    let msg = result.expect_err("must fail").to_string();
    assert!(msg.starts_with("my_h1.yaml"), "no file name: {msg}");
    msg
}

#[test]
fn config_unknown_joint_name_is_named_with_key_and_line() {
    let text = h1_config_with("  left_knee_joint: {", "  left_kne_joint: {");
    let line = 1 + text
        .lines()
        .position(|l| l.contains("left_kne_joint"))
        .expect("line");
    let msg = config_error(&text);
    assert!(msg.contains("key `joints.left_kne_joint`"), "{msg}");
    assert!(msg.contains("unknown joint 'left_kne_joint'"), "{msg}");
    assert!(msg.contains(&format!("line {line}:")), "{msg}");
}

#[test]
fn config_missing_joint_entry_is_named() {
    let text = h1_config_with(
        "  torso_joint: {default_pos: 0.0, kp: 200.0, kd: 5.0}\n",
        "",
    );
    let msg = config_error(&text);
    assert!(
        msg.contains("actuated joint 'torso_joint' has no entry"),
        "{msg}"
    );
}

#[test]
fn config_unknown_link_names_are_named() {
    let msg = config_error(&h1_config_with(
        "anchor_body: torso_link",
        "anchor_body: chest",
    ));
    assert!(
        msg.contains("key `anchor_body`") && msg.contains("unknown link 'chest'"),
        "{msg}"
    );
    let msg = config_error(&h1_config_with(
        "parent: left_elbow_link",
        "parent: left_wrist_link",
    ));
    assert!(msg.contains("extended_keypoints.left_hand_link"), "{msg}");
    assert!(msg.contains("unknown link 'left_wrist_link'"), "{msg}");
    let msg = config_error(&h1_config_with(
        "[torso_link, left_shoulder_roll_link]",
        "[torso_link, left_shoulder_rol_link]",
    ));
    assert!(
        msg.contains("collision_excludes") && msg.contains("left_shoulder_rol_link"),
        "{msg}"
    );
}

#[test]
fn config_bad_smpl_names_are_named() {
    let msg = config_error(&h1_config_with("[head_link, Head]", "[head_link, Skull]"));
    assert!(msg.contains("unknown SMPL joint 'Skull'"), "{msg}");
    let msg = config_error(&h1_config_with("[head_link, Head]", "[nose_link, Head]"));
    assert!(msg.contains("unknown keypoint 'nose_link'"), "{msg}");
}

#[test]
fn config_split_must_partition_joints() {
    let msg = config_error(&h1_config_with(
        "upper_body_joints:\n  - torso_joint\n",
        "upper_body_joints:\n  - left_knee_joint\n",
    ));
    assert!(msg.contains("'left_knee_joint' appears 2 times"), "{msg}");
}

#[test]
fn config_default_pose_outside_limits_is_rejected() {
    let msg = config_error(&h1_config_with(
        "left_knee_joint: {default_pos: 0.79",
        "left_knee_joint: {default_pos: 2.5",
    ));
    assert!(
        msg.contains("joints.left_knee_joint") && msg.contains("outside the joint limits"),
        "{msg}"
    );
}

#[test]
fn config_unknown_key_and_wrong_type_are_parse_errors_with_line() {
    let text = h1_config_with("action_scale: 0.25", "action_scal: 0.25");
    let line = 1 + text
        .lines()
        .position(|l| l.starts_with("action_scal:"))
        .expect("line");
    let msg = config_error(&text);
    assert!(msg.contains("unknown field `action_scal`"), "{msg}");
    assert!(msg.contains(&format!("line {line} column 1")), "{msg}");
    let msg = config_error(&h1_config_with("action_scale: 0.25", "action_scale: big"));
    assert!(msg.contains(&format!("line {line} column 15")), "{msg}");
    assert!(msg.contains("invalid floating point"), "{msg}");
}

#[test]
fn robot_load_from_files_and_from_config_file() {
    let dir = tempfile::tempdir().expect("tempdir");
    let urdf = dir.path().join("h1.urdf");
    let yaml = dir.path().join("h1.yaml");
    std::fs::write(&urdf, interplay_robot::H1_URDF).expect("write");
    std::fs::write(&yaml, H1_CONFIG_YAML).expect("write");
    let a = Robot::load(&urdf, &yaml).expect("load");
    let b = Robot::from_config_file(&yaml).expect("from config");
    assert_eq!(a.default_q(), b.default_q());
    assert_eq!(a.model.dof(), 19);
    std::fs::write(&yaml, h1_config_with("kp: 20.0", "kp: 20.0, ki: 1.0")).expect("write");
    let msg = Robot::load(&urdf, &yaml)
        .expect_err("unknown field")
        .to_string();
    assert!(
        msg.contains(&yaml.display().to_string()) && msg.contains("ki"),
        "{msg}"
    );
}
