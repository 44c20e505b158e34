//! The authored H1 URDF and config against the published tables (h1.md §3–§5, §7), by
//! independent re-derivation; name lookups and limit clamping.

use interplay_robot::{
    H1_JOINT_NAMES, JointKind, Robot, RobotModel, SMPL_JOINT_NAMES, Shape, quat_from_wxyz,
    quat_wxyz, rotation_from_rpy,
};
use nalgebra::{Isometry3, Matrix3, Point3, Vector3};

/// body, mass, COM, inertia-frame quat (w x y z), principal inertias.
type InertialRow = (&'static str, f64, [f64; 3], [f64; 4], [f64; 3]);

/// h1.md §4.1 (left side, torso, pelvis and two right-side rows).
const INERTIALS: &[InertialRow] = &[
    (
        "pelvis",
        5.39,
        [-0.0002, 4e-05, -0.04522],
        [0.498303, 0.499454, -0.500496, 0.501741],
        [0.0490211, 0.0445821, 0.00824619],
    ),
    (
        "left_hip_yaw_link",
        2.244,
        [-0.04923, 0.0001, 0.0072],
        [0.69699, 0.219193, 0.233287, 0.641667],
        [0.00304494, 0.00296885, 0.00189201],
    ),
    (
        "left_hip_roll_link",
        2.232,
        [-0.0058, -0.00319, -9e-05],
        [0.0438242, 0.70721, -0.0729075, 0.701867],
        [0.00243264, 0.00225325, 0.00205492],
    ),
    (
        "left_hip_pitch_link",
        4.152,
        [0.00746, -0.02346, -0.08193],
        [0.979828, 0.0513522, -0.0169854, -0.192382],
        [0.0829503, 0.0821457, 0.00510909],
    ),
    (
        "left_knee_link",
        1.721,
        [-0.00136, -0.00512, -0.1384],
        [0.626132, -0.034227, -0.0416277, 0.777852],
        [0.0125237, 0.0123104, 0.0019428],
    ),
    (
        "left_ankle_link",
        0.446,
        [0.06722, 0.00015, -0.04497],
        [0.489101, 0.503197, 0.565782, 0.432972],
        [0.00220848, 0.00218961, 0.000214202],
    ),
    (
        "right_hip_pitch_link",
        4.152,
        [0.00746, 0.02346, -0.08193],
        [0.979828, -0.0513522, -0.0169854, 0.192382],
        [0.0829503, 0.0821457, 0.00510909],
    ),
    (
        "right_elbow_link",
        0.669,
        [0.15908, 0.000144, -0.015776],
        [-0.0765232, 0.720327, -0.0853116, 0.684102],
        [0.00601829, 0.00600579, 0.000408305],
    ),
    (
        "torso_link",
        17.789,
        [0.000489, 0.002797, 0.20484],
        [0.999989, -0.00130808, -0.00282289, -0.00349105],
        [0.487315, 0.409628, 0.127837],
    ),
    (
        "left_shoulder_pitch_link",
        1.033,
        [0.005045, 0.053657, -0.015715],
        [0.814858, 0.579236, -0.0201072, -0.00936488],
        [0.00129936, 0.000987113, 0.000858198],
    ),
    (
        "left_shoulder_roll_link",
        0.793,
        [0.000679, 0.00115, -0.094076],
        [0.732491, 0.00917179, 0.0766656, 0.676384],
        [0.00170388, 0.00158256, 0.00100336],
    ),
    (
        "left_shoulder_yaw_link",
        0.839,
        [0.01365, 0.002767, -0.16266],
        [0.703042, -0.0331229, -0.0473362, 0.708798],
        [0.00408038, 0.00370367, 0.000622687],
    ),
    (
        "left_elbow_link",
        0.669,
        [0.15908, -0.000144, -0.015776],
        [0.0765232, 0.720327, 0.0853116, 0.684102],
        [0.00601829, 0.00600579, 0.000408305],
    ),
];

#[test]
fn inertia_tensors_equal_rotated_principal_inertias() {
    let model = RobotModel::h1();
    for &(name, mass, com, quat, diag) in INERTIALS {
        let link = &model.links[model.link_index(name).expect(name)];
        let r = quat_from_wxyz(quat).to_rotation_matrix();
        let want =
            r.matrix() * Matrix3::from_diagonal(&Vector3::from(diag)) * r.matrix().transpose();
        let scale = diag.iter().cloned().fold(0.0, f64::max);
        let err = (link.inertial.inertia - want).amax();
        assert!(err < 1e-8 * scale, "{name}: inertia error {err}");
        assert_eq!(link.inertial.mass, mass, "{name}");
        assert_eq!(link.inertial.com, Vector3::from(com), "{name}");
        // the tensor's eigenvalues are the principal inertias
        let mut eig: Vec<f64> = link
            .inertial
            .inertia
            .symmetric_eigenvalues()
            .iter()
            .cloned()
            .collect();
        let mut d = diag.to_vec();
        eig.sort_by(f64::total_cmp);
        d.sort_by(f64::total_cmp);
        for (a, b) in eig.iter().zip(&d) {
            assert!(
                (a - b).abs() < 1e-8 * scale,
                "{name}: eigenvalues {eig:?} vs {d:?}"
            );
        }
    }
}

#[test]
fn right_side_inertials_mirror_the_left_side() {
    // Mirroring y: I_right = M I_left M with M = diag(1, -1, 1); COM y negated.
    let model = RobotModel::h1();
    let m = Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, 1.0));
    for link in model.links.iter().filter(|l| l.name.starts_with("left_")) {
        let right = &model.links[model
            .link_index(&link.name.replace("left_", "right_"))
            .expect("right")];
        assert_eq!(right.inertial.mass, link.inertial.mass);
        assert!(
            (right.inertial.com - m * link.inertial.com).amax() < 1e-12,
            "{}",
            link.name
        );
        let err = (right.inertial.inertia - m * link.inertial.inertia * m).amax();
        assert!(
            err < 1e-6 * link.inertial.inertia.amax(),
            "{}: {err}",
            link.name
        );
    }
}

/// h1.md §5.1 capsules (left side + torso): link, radius, from, to.
const CAPSULES: &[(&str, f64, [f64; 3], [f64; 3])] = &[
    (
        "left_hip_pitch_link",
        0.03,
        [0.02, 0.0, -0.4],
        [-0.02, 0.0, 0.02],
    ),
    (
        "left_hip_pitch_link",
        0.03,
        [0.02, 0.0, -0.4],
        [0.02, 0.0, 0.02],
    ),
    ("left_knee_link", 0.025, [0.02, 0.0, -0.4], [0.02, 0.0, 0.0]),
    (
        "left_ankle_link",
        0.014,
        [-0.035, 0.0, -0.056],
        [0.02, 0.0, -0.045],
    ),
    (
        "left_ankle_link",
        0.014,
        [0.02, 0.0, -0.045],
        [0.115, 0.0, -0.056],
    ),
    (
        "left_ankle_link",
        0.014,
        [0.14, -0.03, -0.056],
        [0.14, 0.03, -0.056],
    ),
    (
        "left_shoulder_roll_link",
        0.04,
        [0.0, 0.01, 0.008],
        [0.0, -0.07, -0.02],
    ),
    (
        "left_shoulder_yaw_link",
        0.03,
        [0.0, 0.0, 0.15],
        [0.0, 0.0, -0.2],
    ),
    (
        "left_elbow_link",
        0.025,
        [0.0, 0.0, 0.0],
        [0.28, 0.0, -0.015],
    ),
    ("torso_link", 0.06, [0.05, 0.0, 0.68], [0.05, 0.0, 0.6]),
    ("torso_link", 0.05, [0.0, -0.1, -0.05], [0.0, 0.1, -0.05]),
];

fn capsule_ends(origin: &Isometry3<f64>, half: f64) -> [Vector3<f64>; 2] {
    [half, -half].map(|h| (origin * Point3::new(0.0, 0.0, h)).coords)
}

#[test]
fn capsules_span_the_published_segments() {
    let model = RobotModel::h1();
    for &(name, radius, a, b) in CAPSULES {
        for (side, sign) in [("left_", 1.0), ("right_", -1.0)] {
            let link_name = name.replacen("left_", side, 1);
            if name == "torso_link" && side == "right_" {
                continue;
            }
            let mirror = |v: [f64; 3]| Vector3::new(v[0], sign * v[1], v[2]);
            let (a, b) = (mirror(a), mirror(b));
            let link = &model.links[model.link_index(&link_name).expect("link")];
            let found = link.collisions.iter().any(|c| match c.shape {
                Shape::Capsule {
                    radius: r,
                    half_height,
                } if r == radius => {
                    let [p, q] = capsule_ends(&c.origin, half_height);
                    let close = |x: Vector3<f64>, y: Vector3<f64>| (x - y).amax() < 1e-9;
                    (close(p, a) && close(q, b)) || (close(p, b) && close(q, a))
                }
                _ => false,
            });
            assert!(
                found,
                "{link_name}: no capsule r {radius} from {a:?} to {b:?}"
            );
        }
    }
}

#[test]
fn collision_set_has_32_primitives_and_expected_shapes() {
    let model = RobotModel::h1();
    let total: usize = model.links.iter().map(|l| l.collisions.len()).sum();
    assert_eq!(total, 32);
    let torso = &model.links[model.link_index("torso_link").expect("torso")];
    let boxed = torso.collisions.iter().find_map(|c| match c.shape {
        Shape::Box { half_extents } => Some((c.origin, half_extents)),
        _ => None,
    });
    let (origin, half) = boxed.expect("torso box");
    assert_eq!(half, Vector3::new(0.07, 0.1, 0.22));
    assert_eq!(origin.translation.vector, Vector3::new(0.0, 0.0, 0.25));
    let helmet = torso.collisions.iter().any(|c| {
        c.shape == Shape::Sphere { radius: 0.073 }
            && c.origin.translation.vector == Vector3::new(0.045, 0.0, 0.68)
    });
    assert!(helmet);
    // hip-yaw cylinder: axis along x (MJCF quat (0.707123, 0, 0.70709, 0)).
    let hip = &model.links[model.link_index("left_hip_yaw_link").expect("hip")];
    let c = &hip.collisions[0];
    assert_eq!(
        c.shape,
        Shape::Cylinder {
            radius: 0.06,
            half_height: 0.035
        }
    );
    let axis = c.origin.rotation * Vector3::z();
    assert!((axis - Vector3::x()).amax() < 1e-4, "{axis:?}");
    // hip-roll cylinder: axis along -y (quat (1, 1, 0, 0) = Rx(90°)).
    let roll = &model.links[model.link_index("right_hip_roll_link").expect("roll")];
    let axis = roll.collisions[0].origin.rotation * Vector3::z();
    assert!((axis + Vector3::y()).amax() < 1e-8, "{axis:?}");
    assert_eq!(
        roll.collisions[0].origin.translation.vector,
        Vector3::new(0.0, 0.02, 0.0)
    );
}

/// h1.md §3: (joint suffix, lower, upper, effort, velocity) for the left side and torso.
const LIMITS: &[(&str, f64, f64, f64, f64)] = &[
    ("left_hip_yaw_joint", -0.43, 0.43, 200.0, 23.0),
    ("left_hip_roll_joint", -0.43, 0.43, 200.0, 23.0),
    ("left_hip_pitch_joint", -1.57, 1.57, 200.0, 23.0),
    ("left_knee_joint", -0.26, 2.05, 300.0, 14.0),
    ("left_ankle_joint", -0.87, 0.52, 40.0, 9.0),
    ("torso_joint", -2.35, 2.35, 200.0, 23.0),
    ("left_shoulder_pitch_joint", -2.87, 2.87, 40.0, 9.0),
    ("left_shoulder_roll_joint", -0.34, 3.11, 40.0, 9.0),
    ("left_shoulder_yaw_joint", -1.3, 4.45, 18.0, 20.0),
    ("left_elbow_joint", -1.25, 2.61, 18.0, 20.0),
];

#[test]
fn joint_limits_match_the_phc_hover_table() {
    let model = RobotModel::h1();
    for &(name, lo, hi, effort, vel) in LIMITS {
        for (side, flip) in [("left_", false), ("right_", true)] {
            if name == "torso_joint" && flip {
                continue;
            }
            let jname = name.replacen("left_", side, 1);
            let j = &model.joints[model.joint_index(&jname).expect("joint")];
            // roll and yaw limits mirror: [lo, hi] -> [-hi, -lo] on the right.
            let mirrored =
                flip && (name.contains("shoulder_roll") || name.contains("shoulder_yaw"));
            let (lo, hi) = if mirrored { (-hi, -lo) } else { (lo, hi) };
            assert_eq!((j.limit.lower, j.limit.upper), (lo, hi), "{jname}");
            assert_eq!((j.limit.effort, j.limit.velocity), (effort, vel), "{jname}");
        }
    }
}

#[test]
fn name_index_round_trips() {
    let model = RobotModel::h1();
    for (i, link) in model.links.iter().enumerate() {
        assert_eq!(model.link_index(&link.name), Some(i));
    }
    for (i, joint) in model.joints.iter().enumerate() {
        assert_eq!(model.joint_index(&joint.name), Some(i));
        assert_eq!(model.dof_of_joint(i), Some(i));
        assert_eq!(model.links[joint.child_link].parent_joint, Some(i));
    }
    assert_eq!(model.joint_index("nope"), None);
    assert_eq!(model.link_index("left_knee_joint"), None);
    assert_eq!(model.dof_index("pelvis"), None);
    let robot = Robot::h1();
    let kps = robot.keypoints();
    for (i, name) in kps.names().iter().enumerate() {
        assert_eq!(kps.index(name), Some(i));
    }
}

#[test]
fn clamping_respects_limits() {
    let model = RobotModel::h1();
    let mut q: Vec<f64> = (0..19)
        .map(|i| if i % 2 == 0 { 10.0 } else { -10.0 })
        .collect();
    assert!(!model.within_limits(&q));
    model.clamp_to_limits(&mut q);
    assert!(model.within_limits(&q));
    let (lo, hi) = model.position_limits();
    for i in 0..19 {
        assert_eq!(q[i], if i % 2 == 0 { hi[i] } else { lo[i] });
    }
    let mut inside = Robot::h1().default_q().to_vec();
    let before = inside.clone();
    model.clamp_to_limits(&mut inside);
    assert_eq!(inside, before);
}

#[test]
fn continuous_joints_are_not_clamped() {
    let text = r#"<robot name="wheel"><link name="a"/><link name="b"/>
      <joint name="spin" type="continuous"><parent link="a"/><child link="b"/></joint></robot>"#;
    let model = RobotModel::from_urdf_str(text, "wheel.urdf").expect("parse");
    assert_eq!(model.joints[0].kind, JointKind::Continuous);
    let mut q = [100.0];
    model.clamp_to_limits(&mut q);
    assert_eq!(q, [100.0]);
}

#[test]
fn h1_config_resolves_to_hover_numbers() {
    let robot = Robot::h1();
    let r = robot.resolved();
    let dof = |n: &str| robot.model.dof_index(n).expect(n);
    assert_eq!(r.kp[dof("left_hip_yaw_joint")], 150.0);
    assert_eq!(r.kp[dof("right_knee_joint")], 200.0);
    assert_eq!(
        (r.kp[dof("left_ankle_joint")], r.kd[dof("left_ankle_joint")]),
        (20.0, 4.0)
    );
    assert_eq!(
        (
            r.kp[dof("right_elbow_joint")],
            r.kd[dof("right_elbow_joint")]
        ),
        (40.0, 10.0)
    );
    assert_eq!(r.default_q[dof("left_hip_pitch_joint")], -0.28);
    assert_eq!(r.default_q[dof("right_knee_joint")], 0.79);
    assert_eq!(r.default_q[dof("left_ankle_joint")], -0.52);
    assert_eq!(r.default_q[dof("left_shoulder_pitch_joint")], 0.28);
    assert_eq!(r.default_q[dof("right_elbow_joint")], 0.52);
    assert_eq!(r.default_q[dof("torso_joint")], 0.0);
    assert_eq!(r.lower_body, (0..10).collect::<Vec<_>>());
    assert_eq!(r.upper_body, (10..19).collect::<Vec<_>>());
    assert_eq!(robot.model.links[r.anchor_link].name, "torso_link");
    let feet: Vec<&str> = r
        .feet
        .iter()
        .map(|&l| robot.model.links[l].name.as_str())
        .collect();
    assert_eq!(feet, ["left_ankle_link", "right_ankle_link"]);
    assert_eq!(robot.config.action_scale, 0.25);
    assert_eq!(robot.config.armature, Some(0.1));
    assert_eq!(robot.config.joint_damping, Some(1.0));
    let excl: Vec<(&str, &str)> = r
        .collision_excludes
        .iter()
        .map(|&(a, b)| {
            (
                robot.model.links[a].name.as_str(),
                robot.model.links[b].name.as_str(),
            )
        })
        .collect();
    assert_eq!(
        excl,
        [
            ("torso_link", "left_shoulder_roll_link"),
            ("torso_link", "right_shoulder_roll_link")
        ]
    );
    assert_eq!(H1_JOINT_NAMES.len(), robot.model.dof());
}

#[test]
fn h1_smpl_correspondence_is_the_phc_fitting_set() {
    let robot = Robot::h1();
    let kps = robot.keypoints();
    let pairs: Vec<(&str, &str)> = robot
        .resolved()
        .smpl_pairs
        .iter()
        .map(|&(k, s)| (kps.points[k].name.as_str(), SMPL_JOINT_NAMES[s]))
        .collect();
    let want = [
        ("pelvis", "Pelvis"),
        ("left_hip_yaw_link", "L_Hip"),
        ("left_knee_link", "L_Knee"),
        ("left_ankle_link", "L_Ankle"),
        ("right_hip_yaw_link", "R_Hip"),
        ("right_knee_link", "R_Knee"),
        ("right_ankle_link", "R_Ankle"),
        ("left_shoulder_roll_link", "L_Shoulder"),
        ("left_elbow_link", "L_Elbow"),
        ("left_hand_link", "L_Hand"),
        ("right_shoulder_roll_link", "R_Shoulder"),
        ("right_elbow_link", "R_Elbow"),
        ("right_hand_link", "R_Hand"),
        ("head_link", "Head"),
        ("left_toe_link", "L_Toe"),
        ("right_toe_link", "R_Toe"),
    ];
    assert_eq!(pairs, want);
}

#[test]
fn extended_keypoints_at_zero_pose_match_reference_table() {
    let robot = Robot::h1();
    let root = Isometry3::translation(0.0, 0.0, 1.06);
    let pos = robot
        .model
        .keypoint_positions(robot.keypoints(), &root, &[0.0; 19])
        .expect("positions");
    let at = |n: &str| pos[robot.keypoints().index(n).expect(n)];
    let (c, s) = (0.43633f64.cos(), 0.43633f64.sin());
    let hand_y = 0.15535 + 0.0565 * c + 0.0165 * s;
    let hand_z = 1.06 + 0.42999 + 0.0565 * s - 0.0165 * c - 0.1343 - 0.198;
    assert!((at("left_hand_link") - Vector3::new(0.3185, hand_y, hand_z)).amax() < 1e-12);
    assert!((at("right_hand_link") - Vector3::new(0.3185, -hand_y, hand_z)).amax() < 1e-12);
    // h1.md §6 prints the hand at (0.3185, 0.21353, 1.16661) (rounded to 1e-5).
    assert!((at("left_hand_link") - Vector3::new(0.3185, 0.21353, 1.16661)).amax() < 5e-6);
    assert!((at("head_link") - Vector3::new(0.0, 0.0, 1.81)).amax() < 1e-12);
    assert!((at("left_toe_link") - Vector3::new(0.119468, 0.20286, 0.0858)).amax() < 1e-12);
    assert!((at("right_toe_link") - Vector3::new(0.119468, -0.20286, 0.0858)).amax() < 1e-12);
}

#[test]
fn quaternion_and_rpy_conventions() {
    // files: w, x, y, z. 25° about x is (0.976296, 0.216438, 0, 0) (h1.md §2).
    let q = rotation_from_rpy([0.43633, 0.0, 0.0]);
    let wxyz = quat_wxyz(&q);
    assert!((wxyz[0] - 0.976296).abs() < 1e-6 && (wxyz[1] - 0.216438).abs() < 1e-6);
    let back = quat_from_wxyz(wxyz);
    assert!(back.angle_to(&q) < 1e-12);
    // rpy = fixed-axis x, y, z: R = Rz(yaw) Ry(pitch) Rx(roll).
    let (r, p, y) = (0.1, -0.2, 0.3);
    let composed = nalgebra::UnitQuaternion::from_axis_angle(&Vector3::z_axis(), y)
        * nalgebra::UnitQuaternion::from_axis_angle(&Vector3::y_axis(), p)
        * nalgebra::UnitQuaternion::from_axis_angle(&Vector3::x_axis(), r);
    assert!(rotation_from_rpy([r, p, y]).angle_to(&composed) < 1e-12);
}
