//! Property-based fuzzing of the URDF loader (issue 18): any text gives a model or a typed
//! error, never a panic. Bounded case counts so it runs in seconds in CI.

use interplay_robot::RobotModel;
use proptest::prelude::*;

/// URDF-ish fragments: real element and attribute names, odd numbers, broken structure.
fn fragment() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("<robot name=\"r\">".to_string()),
        Just("</robot>".to_string()),
        Just("<link name=\"a\">".to_string()),
        Just("<link name=\"b\"/>".to_string()),
        Just("</link>".to_string()),
        Just("<joint name=\"j\" type=\"revolute\">".to_string()),
        Just("<joint name=\"k\" type=\"fixed\">".to_string()),
        Just("</joint>".to_string()),
        Just("<parent link=\"a\"/>".to_string()),
        Just("<child link=\"b\"/>".to_string()),
        Just("<child link=\"a\"/>".to_string()),
        Just("<inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial>".to_string()),
        Just("<origin xyz=\"0 0 1\" rpy=\"0 0 0\"/>".to_string()),
        Just("<axis xyz=\"0 0 1\"/>".to_string()),
        Just("<axis xyz=\"0 0 0\"/>".to_string()),
        Just("<limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"1\"/>".to_string()),
        Just("<visual><geometry><box size=\"1 1 1\"/></geometry></visual>".to_string()),
        Just("<collision><geometry><sphere radius=\"0.1\"/></geometry></collision>".to_string()),
        Just("<mass value=\"-1\"/>".to_string()),
        Just("<mass value=\"1e999\"/>".to_string()),
        Just("<!-- c -->".to_string()),
        Just("<?xml version=\"1.0\"?>".to_string()),
        Just("\"".to_string()),
        Just("<".to_string()),
        Just(">".to_string()),
        "[ -~]{0,6}",
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn urdf_text_never_panics(parts in proptest::collection::vec(fragment(), 0..30)) {
        let _ = RobotModel::from_urdf_str(&parts.concat(), "fuzz.urdf");
    }

    #[test]
    fn urdf_inside_a_robot_never_panics(parts in proptest::collection::vec(fragment(), 0..30)) {
        let text = format!("<robot name=\"r\">{}</robot>", parts.concat());
        let _ = RobotModel::from_urdf_str(&text, "fuzz.urdf");
    }
}
