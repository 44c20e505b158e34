//! The authored Unitree G1 (29 DoF) URDF against MuJoCo: joint order, limits, efforts, axes,
//! inertials, total mass, collision primitives and forward kinematics of every body at the
//! zero pose, the default pose and seeded random poses, computed with MuJoCo from MuJoCo
//! Menagerie's unitree_g1 by `assets/robots/g1/mujoco_fk_fixture.py`
//! (`tests/data/g1_mujoco_fk.json`). Keypoint Jacobians against central differences.

mod common;

use common::{finite_difference, lowest_z, random_q, random_root};
use std::collections::BTreeMap;
use std::path::PathBuf;

use interplay_robot::{
    JointKind, Keypoint, KeypointSet, ROOT_DOF, RobotModel, Shape, quat_from_wxyz,
};
use nalgebra::{Isometry3, Matrix3, Translation3, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Deserialize;

#[derive(Deserialize)]
struct Fixture {
    total_mass: f64,
    joints: Vec<FixtureJoint>,
    bodies: Vec<FixtureBody>,
    geoms: Vec<FixtureGeom>,
    poses: Vec<FixturePose>,
}

#[derive(Deserialize)]
struct FixtureJoint {
    name: String,
    body: String,
    axis: [f64; 3],
    range: [f64; 2],
    effort: f64,
}

#[derive(Deserialize)]
struct FixtureBody {
    name: String,
    parent: String,
    mass: f64,
    com: [f64; 3],
    inertia: [[f64; 3]; 3],
}

#[derive(Deserialize)]
struct FixtureGeom {
    name: String,
    body: String,
    #[serde(rename = "type")]
    kind: String,
    size: [f64; 3],
    pos: [f64; 3],
    quat: [f64; 4],
}

#[derive(Deserialize)]
struct FixturePose {
    name: String,
    root_pos: [f64; 3],
    root_quat: [f64; 4],
    q: BTreeMap<String, f64>,
    bodies: BTreeMap<String, FixtureFrame>,
    lowest_collision_z: f64,
}

#[derive(Deserialize)]
struct FixtureFrame {
    pos: [f64; 3],
    quat: [f64; 4],
}

fn manifest_path(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn model() -> RobotModel {
    RobotModel::from_urdf_file(manifest_path("../../assets/robots/g1/g1.urdf")).expect("g1.urdf")
}

fn fixture() -> Fixture {
    let path = manifest_path("tests/data/g1_mujoco_fk.json");
    let text = std::fs::read_to_string(&path).expect("fixture");
    // JSON is YAML 1.2 flow syntax; serde-saphyr is this crate's parser.
    serde_saphyr::from_str(&text).expect("fixture parses")
}

fn root_of(pose: &FixturePose) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(Vector3::from(pose.root_pos)),
        quat_from_wxyz(pose.root_quat),
    )
}

/// The fixture's joint values in our `q` order, by joint name.
fn q_of(model: &RobotModel, pose: &FixturePose) -> Vec<f64> {
    assert_eq!(pose.q.len(), model.dof(), "{}", pose.name);
    let mut q = vec![f64::NAN; model.dof()];
    for (name, &v) in &pose.q {
        q[model.dof_index(name).expect(name)] = v;
    }
    q
}

const G1_LINKS: usize = 30;
const G1_DOF: usize = 29;

#[test]
fn links_and_joints_follow_mujoco_body_order() {
    let (model, fx) = (model(), fixture());
    assert_eq!(model.name, "g1");
    assert_eq!(model.links.len(), G1_LINKS);
    assert_eq!(model.joints.len(), G1_DOF);
    assert_eq!(model.dof(), G1_DOF);
    assert!(model.joints.iter().all(|j| j.kind == JointKind::Revolute));
    assert_eq!(model.links[0].name, "pelvis");
    let names: Vec<&str> = fx.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(
        model.dof_names(),
        names,
        "joint order = MJCF depth-first order"
    );
    let bodies: Vec<&str> = fx.bodies.iter().map(|b| b.name.as_str()).collect();
    let links: Vec<&str> = model.links.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(links, bodies, "link order = MuJoCo body order");
    for (i, j) in fx.joints.iter().enumerate() {
        // Joint i moves body i + 1, and every link's parent is MuJoCo's parent body.
        let joint = &model.joints[i];
        assert_eq!(joint.child_link, i + 1, "{}", j.name);
        assert_eq!(model.links[joint.child_link].name, j.body);
        let parent = &fx.bodies[i + 1].parent;
        assert_eq!(&model.links[joint.parent_link].name, parent, "{}", j.name);
    }
}

#[test]
fn limits_efforts_and_axes_match_mujoco() {
    let (model, fx) = (model(), fixture());
    for fj in &fx.joints {
        let joint = &model.joints[model.joint_index(&fj.name).expect(&fj.name)];
        assert_eq!(joint.limit.lower, fj.range[0], "{} lower", fj.name);
        assert_eq!(joint.limit.upper, fj.range[1], "{} upper", fj.name);
        assert_eq!(joint.limit.effort, fj.effort, "{} effort", fj.name);
        let axis = Vector3::from(fj.axis);
        assert!(
            (joint.axis.into_inner() - axis).amax() < 1e-15,
            "{} axis",
            fj.name
        );
    }
}

/// Unitree's G1 velocity limits (rad/s; BeyondMimic `velocity_limit_sim`), by joint kind.
const VELOCITY: &[(&str, f64)] = &[
    ("hip_pitch", 32.0),
    ("hip_roll", 20.0),
    ("hip_yaw", 32.0),
    ("knee", 20.0),
    ("ankle_pitch", 37.0),
    ("ankle_roll", 37.0),
    ("waist_yaw", 32.0),
    ("waist_roll", 37.0),
    ("waist_pitch", 37.0),
    ("shoulder_pitch", 37.0),
    ("shoulder_roll", 37.0),
    ("shoulder_yaw", 37.0),
    ("elbow", 37.0),
    ("wrist_roll", 37.0),
    ("wrist_pitch", 22.0),
    ("wrist_yaw", 22.0),
];

#[test]
fn velocity_limits_are_unitrees() {
    let model = model();
    for joint in &model.joints {
        let kind = joint.name.trim_end_matches("_joint");
        let kind = kind
            .strip_prefix("left_")
            .or_else(|| kind.strip_prefix("right_"))
            .unwrap_or(kind);
        let want = VELOCITY.iter().find(|(k, _)| *k == kind).expect(kind).1;
        assert_eq!(joint.limit.velocity, want, "{}", joint.name);
    }
}

#[test]
fn inertials_match_mujoco() {
    let (model, fx) = (model(), fixture());
    for fb in &fx.bodies {
        let link = &model.links[model.link_index(&fb.name).expect(&fb.name)];
        let i = &link.inertial;
        assert!(
            (i.mass - fb.mass).abs() <= 1e-12 * fb.mass,
            "{} mass",
            fb.name
        );
        assert!(
            (i.com - Vector3::from(fb.com)).amax() < 1e-12,
            "{} com",
            fb.name
        );
        // MuJoCo's principal inertia rotated into the body frame, R diag R^T.
        let want = Matrix3::from_fn(|r, c| fb.inertia[r][c]);
        let scale = want.diagonal().amax();
        let err = (i.inertia - want).amax();
        assert!(err <= 1e-9 * scale, "{} inertia: error {err:e}", fb.name);
        assert!((i.inertia - i.inertia.transpose()).amax() == 0.0);
    }
}

#[test]
fn total_mass_matches_mujoco() {
    let (model, fx) = (model(), fixture());
    let rel = (model.total_mass() - fx.total_mass).abs() / fx.total_mass;
    assert!(
        rel < 1e-9,
        "total mass {} vs MuJoCo {}",
        model.total_mass(),
        fx.total_mass
    );
    assert!((model.total_mass() - 33.341142).abs() < 1e-9);
}

#[test]
fn fk_of_every_body_matches_mujoco_at_every_pose() {
    let (model, fx) = (model(), fixture());
    assert!(fx.poses.len() >= 7, "zero, default and five random poses");
    assert_eq!(fx.poses[0].name, "zero");
    let (mut max_pos, mut max_ang) = (0.0f64, 0.0f64);
    for pose in &fx.poses {
        let q = q_of(&model, pose);
        assert!(model.within_limits(&q), "{}", pose.name);
        let poses = model.fk(&root_of(pose), &q).expect("fk");
        assert_eq!(pose.bodies.len(), model.links.len());
        for (name, frame) in &pose.bodies {
            let got = &poses[model.link_index(name).expect(name)];
            let pos_err = (got.translation.vector - Vector3::from(frame.pos)).amax();
            let ang_err = got.rotation.angle_to(&quat_from_wxyz(frame.quat));
            assert!(
                pos_err < 1e-6,
                "{} {name}: position error {pos_err:e} m",
                pose.name
            );
            assert!(
                ang_err < 1e-6,
                "{} {name}: orientation error {ang_err:e} rad",
                pose.name
            );
            max_pos = max_pos.max(pos_err);
            max_ang = max_ang.max(ang_err);
        }
    }
    eprintln!("G1 FK vs MuJoCo: max position error {max_pos:e} m, max angle error {max_ang:e} rad");
}

#[test]
fn random_poses_move_every_joint() {
    // The random poses exercise every axis: no joint sits at 0 in all of them.
    let (model, fx) = (model(), fixture());
    let random: Vec<_> = fx
        .poses
        .iter()
        .filter(|p| p.name.starts_with("random"))
        .collect();
    assert!(random.len() >= 5);
    for name in model.dof_names() {
        assert!(random.iter().all(|p| p.q[name].abs() > 1e-3), "{name}");
    }
}

#[test]
fn collision_primitives_match_mujoco_geoms() {
    let (model, fx) = (model(), fixture());
    let total: usize = model.links.iter().map(|l| l.collisions.len()).sum();
    assert_eq!(
        total,
        fx.geoms.len(),
        "one URDF collision per MJX primitive"
    );
    for link in &model.links {
        let geoms: Vec<_> = fx.geoms.iter().filter(|g| g.body == link.name).collect();
        assert_eq!(link.collisions.len(), geoms.len(), "{}", link.name);
        for (c, g) in link.collisions.iter().zip(geoms) {
            let label = format!("{} / {}", link.name, g.name);
            let centre = c.origin.translation.vector;
            assert!(
                (centre - Vector3::from(g.pos)).amax() < 1e-12,
                "{label} centre"
            );
            let rot = quat_from_wxyz(g.quat);
            match (c.shape, g.kind.as_str()) {
                (Shape::Sphere { radius }, "sphere") => assert_eq!(radius, g.size[0], "{label}"),
                (
                    Shape::Capsule {
                        radius,
                        half_height,
                    },
                    "capsule",
                ) => {
                    assert_eq!(radius, g.size[0], "{label}");
                    assert!(
                        (half_height - g.size[1]).abs() < 1e-12,
                        "{label} half length"
                    );
                    // The segment axis (local z) agrees up to direction.
                    let ours = c.origin.rotation * Vector3::z();
                    let theirs = rot * Vector3::z();
                    assert!(ours.dot(&theirs).abs() > 1.0 - 1e-12, "{label} axis");
                }
                (Shape::Box { half_extents }, "box") => {
                    assert!(
                        (half_extents - Vector3::from(g.size)).amax() < 1e-12,
                        "{label}"
                    );
                    assert!(c.origin.rotation.angle_to(&rot) < 1e-12, "{label} rotation");
                }
                (shape, kind) => panic!("{label}: {shape:?} vs MuJoCo {kind}"),
            }
        }
    }
}

#[test]
fn lowest_collision_point_matches_mujoco_at_every_pose() {
    let (model, fx) = (model(), fixture());
    for pose in &fx.poses {
        let links = model.fk(&root_of(pose), &q_of(&model, pose)).expect("fk");
        let low = model
            .links
            .iter()
            .zip(&links)
            .flat_map(|(l, p)| {
                l.collisions
                    .iter()
                    .map(move |c| lowest_z(&c.shape, &(p * c.origin)))
            })
            .fold(f64::INFINITY, f64::min);
        let err = (low - pose.lowest_collision_z).abs();
        assert!(
            err < 1e-6,
            "{}: lowest z {low} vs MuJoCo {}",
            pose.name,
            pose.lowest_collision_z
        );
    }
}

#[test]
fn zero_pose_landmarks() {
    // Hand-checkable facts of the zero pose with the root at the origin: the waist roll and
    // torso frames sit at (-0.0039635, 0, 0.044); the legs hang straight (the hip roll body's
    // -10 degree pitch is undone at the knee), so the ankle roll frames are level.
    let model = model();
    let poses = model
        .fk(&Isometry3::identity(), &[0.0; G1_DOF])
        .expect("fk");
    let at = |name: &str| &poses[model.link_index(name).expect(name)];
    let torso = at("torso_link");
    assert!((torso.translation.vector - Vector3::new(-0.0039635, 0.0, 0.044)).amax() < 1e-15);
    assert!(torso.rotation.angle() < 1e-15);
    for side in ["left", "right"] {
        let foot = at(&format!("{side}_ankle_roll_link"));
        assert!(foot.rotation.angle() < 1e-6, "{side} foot level");
        let hip = at(&format!("{side}_hip_roll_link"));
        let (_, pitch, _) = hip.rotation.euler_angles();
        assert!(
            (pitch + 0.174899984).abs() < 1e-8,
            "{side} hip roll frame pitch {pitch}"
        );
    }
}

/// Every link origin plus points off the link origins (hands, head, toes, a COM).
fn keypoints(model: &RobotModel) -> KeypointSet {
    let mut set = KeypointSet::links(model);
    for (name, parent, offset) in [
        ("left_hand_link", "left_wrist_yaw_link", [0.08, 0.0, 0.0]),
        ("right_hand_link", "right_wrist_yaw_link", [0.08, 0.0, 0.0]),
        ("head_link", "torso_link", [0.0, 0.0, 0.43]),
        ("left_toe_link", "left_ankle_roll_link", [0.08, 0.0, 0.0]),
        ("right_toe_link", "right_ankle_roll_link", [0.08, 0.0, 0.0]),
        (
            "left_knee_com",
            "left_knee_link",
            [0.005457, 0.003964, -0.12074],
        ),
    ] {
        set.points.push(Keypoint {
            name: name.into(),
            link: model.link_index(parent).expect(parent),
            offset: Vector3::from(offset),
        });
    }
    set
}

#[test]
fn g1_keypoint_jacobian_matches_central_differences() {
    let model = model();
    let kps = keypoints(&model);
    assert_eq!(kps.len(), G1_LINKS + 6);
    let mut rng = ChaCha8Rng::seed_from_u64(29);
    for _ in 0..5 {
        let root = random_root(&mut rng, 0.8);
        let q = random_q(&model, &mut rng);
        let analytic = model.keypoint_jacobian(&kps, &root, &q).expect("jacobian");
        assert_eq!(analytic.shape(), (3 * kps.len(), ROOT_DOF + G1_DOF));
        let numeric = finite_difference(&model, &kps, &root, &q);
        let err = (&analytic - &numeric).amax();
        assert!(err < 1e-7, "max |analytic - numeric| = {err}");
    }
}

#[test]
fn hand_jacobian_is_zero_for_other_chains() {
    let model = model();
    let kps = keypoints(&model);
    let hand = kps.index("left_hand_link").expect("hand");
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let q = random_q(&model, &mut rng);
    let jac = model
        .keypoint_jacobian(&kps, &random_root(&mut rng, 0.8), &q)
        .expect("jacobian");
    for name in model.dof_names() {
        let col = ROOT_DOF + model.dof_index(name).expect("joint");
        let moves = jac.fixed_view::<3, 1>(3 * hand, col).amax() > 0.0;
        let on_chain = name.starts_with("left_")
            && !name.contains("hip")
            && !name.contains("knee")
            && !name.contains("ankle")
            || name.starts_with("waist_");
        assert_eq!(moves, on_chain, "{name}");
    }
}
