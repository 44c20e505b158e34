//! Generic URDF features: rotated inertial frames, meshes, dynamics, link ordering.

use interplay_robot::{RobotModel, Shape};
use nalgebra::{Matrix3, Vector3};

const TEXT: &str = r#"<robot name="generic">
  <link name="child_b">
    <collision><geometry><mesh filename="package://x/y.stl"/></geometry></collision>
    <collision><origin xyz="0 0 0.1"/><geometry><cylinder radius="0.2" length="0.6"/></geometry></collision>
  </link>
  <link name="base">
    <inertial>
      <origin xyz="0.1 0.2 0.3" rpy="0 0 1.5707963267948966"/>
      <mass value="2"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="2" iyz="0" izz="3"/>
    </inertial>
  </link>
  <link name="child_a"/>
  <joint name="to_a" type="revolute">
    <parent link="base"/><child link="child_a"/>
    <limit lower="-1" upper="1" effort="5" velocity="2"/>
    <dynamics damping="0.5" friction="0.25"/>
  </joint>
  <joint name="to_b" type="fixed"><parent link="child_a"/><child link="child_b"/></joint>
</robot>"#;

#[test]
fn inertia_is_rotated_into_the_link_frame() {
    let model = RobotModel::from_urdf_str(TEXT, "generic.urdf").expect("parse");
    let base = &model.links[model.link_index("base").expect("base")];
    // a 90° yaw swaps the x and y principal axes
    let want = Matrix3::from_diagonal(&Vector3::new(2.0, 1.0, 3.0));
    assert!((base.inertial.inertia - want).amax() < 1e-12);
    assert_eq!(base.inertial.com, Vector3::new(0.1, 0.2, 0.3));
    assert_eq!(model.total_mass(), 2.0);
}

#[test]
fn links_are_topologically_ordered_and_meshes_skipped() {
    let model = RobotModel::from_urdf_str(TEXT, "generic.urdf").expect("parse");
    let names: Vec<&str> = model.links.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(names, ["base", "child_a", "child_b"]);
    assert_eq!(model.dof(), 1);
    assert_eq!(model.dof_names(), ["to_a"]);
    assert_eq!(model.dof_index("to_b"), None);
    assert_eq!(model.joint_index("to_b"), Some(1));
    let b = &model.links[2];
    assert_eq!(b.collisions.len(), 1);
    assert_eq!(
        b.collisions[0].shape,
        Shape::Cylinder {
            radius: 0.2,
            half_height: 0.3
        }
    );
    let j = &model.joints[0];
    assert_eq!((j.dynamics.damping, j.dynamics.friction), (0.5, 0.25));
    assert_eq!((j.limit.effort, j.limit.velocity), (5.0, 2.0));
    assert_eq!(j.axis.into_inner(), Vector3::x(), "URDF default axis is +x");
    assert_eq!(model.chain(2), &[0]);
}

#[test]
fn transmission_joints_are_not_model_joints() {
    // ROS URDFs nest `<joint name>` (no type, no parent) inside `<transmission>`.
    let text = r#"<robot name="ros">
  <link name="a"/><link name="b"/>
  <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <transmission name="t"><type>transmission_interface/SimpleTransmission</type>
    <joint name="j"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="m"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
</robot>"#;
    let model = RobotModel::from_urdf_str(text, "ros.urdf").expect("parse");
    assert_eq!(model.dof_names(), ["j"]);
}
