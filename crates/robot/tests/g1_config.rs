//! The authored G1 robot config (`assets/robots/g1/g1.yaml`) against its URDF, the MuJoCo
//! fixture (`tests/data/g1_mujoco_fk.json`) and the published recipes it restates:
//! BeyondMimic's gains (kp = armature·ω², kd = 2ζ·armature·ω, ω = 2π·10 Hz, ζ = 2; action
//! scale 0.25·effort/kp) and default pose, the spawn height, SMPL part links, body sets,
//! SMPL correspondence and collision excludes.

mod common;

use common::lowest_z;
use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;

use interplay_robot::{Robot, SMPL_JOINT_NAMES, Shape};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use serde::Deserialize;

fn manifest_path(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn g1() -> Robot {
    let dir = manifest_path("../../assets/robots/g1");
    Robot::load(dir.join("g1.urdf"), dir.join("g1.yaml")).expect("g1 loads")
}

#[derive(Deserialize)]
struct Fixture {
    joints: Vec<FixtureJoint>,
}

#[derive(Deserialize)]
struct FixtureJoint {
    name: String,
    armature: f64,
}

/// The MJX variant's armature per joint, as MuJoCo compiled it.
fn mujoco_armature() -> BTreeMap<String, f64> {
    let text =
        std::fs::read_to_string(manifest_path("tests/data/g1_mujoco_fk.json")).expect("fixture");
    let fx: Fixture = serde_saphyr::from_str(&text).expect("fixture parses");
    fx.joints
        .into_iter()
        .map(|j| (j.name, j.armature))
        .collect()
}

const OMEGA: f64 = 2.0 * std::f64::consts::PI * 10.0;
const ZETA: f64 = 2.0;

fn rel_err(got: f64, want: f64) -> f64 {
    (got - want).abs() / want.abs()
}

#[test]
fn loads_by_file_and_by_config() {
    let robot = g1();
    assert_eq!(robot.config.name, "g1");
    assert_eq!(robot.config.urdf.as_deref(), Some("g1.urdf"));
    assert_eq!(robot.config.anchor_body, "torso_link");
    assert_eq!(
        robot.config.feet,
        ["left_ankle_roll_link", "right_ankle_roll_link"]
    );
    let by_config = Robot::from_config_file(manifest_path("../../assets/robots/g1/g1.yaml"))
        .expect("from_config_file");
    assert_eq!(by_config.model.dof(), 29);
}

#[test]
fn every_joint_has_gains_armature_and_action_scale() {
    let robot = g1();
    assert_eq!(robot.config.joints.len(), robot.model.dof());
    assert_eq!(robot.config.action_scale, 0.25);
    for name in robot.model.dof_names() {
        let jc = &robot.config.joints[name];
        assert!(jc.kp > 0.0 && jc.kd > 0.0, "{name}");
        assert!(jc.armature.is_some(), "{name} armature");
        assert!(jc.action_scale.is_some(), "{name} action_scale");
    }
}

#[test]
fn armature_is_mujocos() {
    let robot = g1();
    let mj = mujoco_armature();
    assert_eq!(mj.len(), robot.model.dof());
    for (name, &want) in &mj {
        let got = robot.config.joints[name.as_str()].armature.expect(name);
        assert!(rel_err(got, want) < 1e-12, "{name}: {got} vs MuJoCo {want}");
    }
}

#[test]
fn gains_follow_the_beyondmimic_formula() {
    let robot = g1();
    for (name, jc) in &robot.config.joints {
        let a = jc.armature.expect(name);
        let kp = a * OMEGA * OMEGA;
        let kd = 2.0 * ZETA * a * OMEGA;
        assert!(rel_err(jc.kp, kp) < 1e-9, "{name}: kp {} vs {kp}", jc.kp);
        assert!(rel_err(jc.kd, kd) < 1e-9, "{name}: kd {} vs {kd}", jc.kd);
    }
}

#[test]
fn action_scale_is_quarter_effort_over_kp() {
    let robot = g1();
    for (name, jc) in &robot.config.joints {
        let j = robot.model.joint_index(name).expect(name);
        let effort = robot.model.joints[j].limit.effort;
        let want = 0.25 * effort / jc.kp;
        let got = jc.action_scale.expect(name);
        assert!(rel_err(got, want) < 1e-9, "{name}: {got} vs {want}");
    }
    // Spot values: hip pitch 0.25·88/(0.01017752004·ω²), wrist pitch 0.25·5/(0.00425·ω²).
    let scale = |n: &str| robot.config.joints[n].action_scale.expect(n);
    assert!((scale("left_hip_pitch_joint") - 0.547546).abs() < 1e-6);
    assert!((scale("right_wrist_pitch_joint") - 0.0745009).abs() < 1e-6);
}

/// BeyondMimic G1 `init_state.joint_pos`; joints not listed are 0.
const DEFAULT_POSE: &[(&str, f64)] = &[
    ("left_hip_pitch_joint", -0.312),
    ("right_hip_pitch_joint", -0.312),
    ("left_knee_joint", 0.669),
    ("right_knee_joint", 0.669),
    ("left_ankle_pitch_joint", -0.363),
    ("right_ankle_pitch_joint", -0.363),
    ("left_elbow_joint", 0.6),
    ("right_elbow_joint", 0.6),
    ("left_shoulder_roll_joint", 0.2),
    ("left_shoulder_pitch_joint", 0.2),
    ("right_shoulder_roll_joint", -0.2),
    ("right_shoulder_pitch_joint", 0.2),
];

#[test]
fn default_pose_is_beyondmimics_and_within_limits() {
    let robot = g1();
    let q = robot.default_q();
    assert!(robot.model.within_limits(q));
    for name in robot.model.dof_names() {
        let want = DEFAULT_POSE
            .iter()
            .find(|(n, _)| *n == name)
            .map_or(0.0, |p| p.1);
        let got = q[robot.model.dof_index(name).expect(name)];
        assert_eq!(got, want, "{name}");
        let limit = robot.model.joints[robot.model.joint_index(name).expect(name)].limit;
        assert!(
            limit.lower < got && got < limit.upper,
            "{name} strictly inside"
        );
    }
}

#[test]
fn spawn_height_puts_the_feet_on_the_floor() {
    let robot = g1();
    let model = &robot.model;
    let root = Isometry3::from_parts(
        Translation3::new(0.0, 0.0, robot.config.spawn_height),
        UnitQuaternion::identity(),
    );
    let poses = model.fk(&root, robot.default_q()).expect("fk");
    let lowest = |links: &mut dyn Iterator<Item = usize>| {
        links
            .flat_map(|l| {
                let p = poses[l];
                model.links[l]
                    .collisions
                    .iter()
                    .map(move |c| lowest_z(&c.shape, &(p * c.origin)))
            })
            .fold(f64::INFINITY, f64::min)
    };
    let feet = robot.resolved().feet.clone();
    let foot_low = lowest(&mut feet.iter().copied());
    assert!(foot_low.abs() < 5e-3, "lowest foot point at z = {foot_low}");
    let others = lowest(&mut (0..model.links.len()).filter(|l| !feet.contains(l)));
    assert!(
        others > 0.02,
        "only the feet touch the floor (next lowest {others})"
    );
    for &f in &feet {
        let z = lowest(&mut std::iter::once(f));
        assert!(z.abs() < 5e-3, "{} at {z}", model.links[f].name);
    }
}

#[test]
fn smpl_part_links_name_a_link_for_every_smpl_joint() {
    let robot = g1();
    let parts = &robot.config.smpl_part_links;
    assert_eq!(parts.len(), SMPL_JOINT_NAMES.len());
    for smpl in SMPL_JOINT_NAMES {
        let link = parts.get(smpl).unwrap_or_else(|| panic!("{smpl} missing"));
        assert!(robot.model.link_index(link).is_some(), "{smpl} -> {link}");
        // Every part link carries collision geometry (it is the link contacts land on).
        let l = robot.model.link_index(link).expect(link);
        assert!(
            !robot.model.links[l].collisions.is_empty(),
            "{smpl} -> {link}"
        );
    }
    let part = |s: &str| parts[s].as_str();
    assert_eq!(part("L_Hip"), "left_hip_yaw_link");
    assert_eq!(part("R_Knee"), "right_knee_link");
    assert_eq!(part("L_Toe"), part("L_Ankle"));
    assert_eq!(part("Head"), "torso_link");
    assert_eq!(part("R_Shoulder"), "right_shoulder_yaw_link");
    assert_eq!(part("L_Elbow"), "left_elbow_link");
    assert_eq!(part("L_Hand"), part("L_Wrist"));
    assert_eq!(part("R_Hand"), "right_wrist_yaw_link");
}

#[test]
fn body_sets_are_keypoints_and_nested() {
    let robot = g1();
    let sets = robot.config.body_sets.as_ref().expect("body_sets");
    let kps = robot.keypoints();
    for (set, names) in [
        ("tracked", &sets.tracked),
        ("lower", &sets.lower),
        ("vr", &sets.vr),
        ("interaction", &sets.interaction),
    ] {
        let unique: BTreeSet<_> = names.iter().collect();
        assert_eq!(unique.len(), names.len(), "{set} has duplicates");
        for n in names {
            assert!(kps.index(n).is_some(), "{set}: unknown keypoint {n}");
        }
    }
    let tracked: BTreeSet<&str> = sets.tracked.iter().map(String::as_str).collect();
    // Every link plus hands and head.
    assert_eq!(tracked.len(), robot.model.links.len() + 3);
    for link in &robot.model.links {
        assert!(tracked.contains(link.name.as_str()), "{}", link.name);
    }
    for n in sets.lower.iter().chain(&sets.vr).chain(&sets.interaction) {
        assert!(tracked.contains(n.as_str()), "{n} not tracked");
    }
    // Lower = pelvis + the 12 leg links.
    assert_eq!(sets.lower.len(), 13);
    assert!(
        sets.lower
            .iter()
            .all(|n| { n == "pelvis" || ["hip", "knee", "ankle"].iter().any(|p| n.contains(p)) })
    );
    assert_eq!(sets.vr, ["left_hand_link", "right_hand_link", "head_link"]);
    assert_eq!(sets.interaction.len(), 8);
}

#[test]
fn extended_keypoints_sit_where_documented() {
    let robot = g1();
    let model = &robot.model;
    let kps = robot.keypoints();
    let poses = model
        .fk(&Isometry3::identity(), &vec![0.0; model.dof()])
        .expect("fk");
    let pos = kps.positions(&poses).expect("positions");
    let at = |n: &str| pos[kps.index(n).expect(n)];
    let link = |n: &str| poses[model.link_index(n).expect(n)].translation.vector;
    // Zero pose: the wrist and torso frames are world-aligned up to the shoulder's built-in
    // rotation; the head is 0.43 m above the torso origin.
    assert!((at("head_link") - link("torso_link") - Vector3::new(0.0, 0.0, 0.43)).amax() < 1e-12);
    for side in ["left", "right"] {
        let toe = at(&format!("{side}_toe_link")) - link(&format!("{side}_ankle_roll_link"));
        assert!(
            (toe - Vector3::new(0.08, 0.0, 0.0)).amax() < 1e-6,
            "{side} toe"
        );
        let hand = at(&format!("{side}_hand_link")) - link(&format!("{side}_wrist_yaw_link"));
        assert!((hand.norm() - 0.08).abs() < 1e-12, "{side} hand");
    }
}

#[test]
fn smpl_correspondence_resolves() {
    let robot = g1();
    let pairs = &robot.resolved().smpl_pairs;
    assert_eq!(pairs.len(), robot.config.smpl_correspondence.len());
    assert_eq!(pairs.len(), 18);
    let smpl: BTreeSet<usize> = pairs.iter().map(|p| p.1).collect();
    assert_eq!(smpl.len(), pairs.len(), "each SMPL joint once");
    let robot_side: BTreeSet<usize> = pairs.iter().map(|p| p.0).collect();
    assert_eq!(robot_side.len(), pairs.len(), "each keypoint once");
    // Left keypoints go to left SMPL joints.
    for (kp, s) in &robot.config.smpl_correspondence {
        if kp.starts_with("left_") {
            assert!(s.starts_with("L_"), "{kp} <-> {s}");
        }
        if kp.starts_with("right_") {
            assert!(s.starts_with("R_"), "{kp} <-> {s}");
        }
    }
}

/// Distance between segments [p0, p1] and [q0, q1] (closest points, clamped).
fn segment_distance(p0: Point3<f64>, p1: Point3<f64>, q0: Point3<f64>, q1: Point3<f64>) -> f64 {
    let (d1, d2, r) = (p1 - p0, q1 - q0, p0 - q0);
    let (a, e, f) = (d1.dot(&d1), d2.dot(&d2), d2.dot(&r));
    let (s, t) = if a < 1e-18 && e < 1e-18 {
        (0.0, 0.0)
    } else if a < 1e-18 {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(&r);
        if e < 1e-18 {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(&d2);
            let denom = a * e - b * b;
            let mut s = if denom > 1e-18 {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t = (b * s + f) / e;
            if t < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            }
            (s, t)
        }
    };
    ((p0 + d1 * s) - (q0 + d2 * t)).norm()
}

/// A sphere or capsule as (segment end points in the world, radius); boxes are skipped.
fn swept(shape: &Shape, pose: &Isometry3<f64>) -> Option<(Point3<f64>, Point3<f64>, f64)> {
    match *shape {
        Shape::Sphere { radius } => {
            let c = pose * Point3::origin();
            Some((c, c, radius))
        }
        Shape::Capsule {
            radius,
            half_height,
        } => Some((
            pose * Point3::new(0.0, 0.0, -half_height),
            pose * Point3::new(0.0, 0.0, half_height),
            radius,
        )),
        _ => None,
    }
}

#[test]
fn collision_excludes_are_near_neighbours_that_touch_at_rest() {
    let robot = g1();
    let model = &robot.model;
    let excludes = &robot.resolved().collision_excludes;
    assert_eq!(excludes.len(), 6);
    let zero = vec![0.0; model.dof()];
    let rest: Vec<Vec<Isometry3<f64>>> = [zero.as_slice(), robot.default_q()]
        .iter()
        .map(|q| model.fk(&Isometry3::identity(), q).expect("fk"))
        .collect();
    let parent_link = |l: usize| {
        model.links[l]
            .parent_joint
            .map(|j| model.joints[j].parent_link)
    };
    for &(a, b) in excludes {
        let names = format!("{} / {}", model.links[a].name, model.links[b].name);
        // Not joined by a joint (the simulator excludes those already), but one
        // geometry-less link apart.
        let grandparent = |l: usize| parent_link(l).and_then(parent_link);
        let (parent, child) = if grandparent(b) == Some(a) {
            (a, b)
        } else {
            (b, a)
        };
        assert_eq!(grandparent(child), Some(parent), "{names}: grandparent");
        let middle = parent_link(child).expect("child has a parent");
        assert!(
            model.links[middle].collisions.is_empty(),
            "{names}: middle link"
        );
        // Their primitives overlap, or come within 5 mm, at the zero or default pose.
        let gap = rest
            .iter()
            .flat_map(|poses| {
                let shapes = |l: usize| {
                    model.links[l]
                        .collisions
                        .iter()
                        .filter_map(move |c| swept(&c.shape, &(poses[l] * c.origin)))
                        .collect::<Vec<_>>()
                };
                let (sa, sb) = (shapes(a), shapes(b));
                sa.iter()
                    .flat_map(|&(p0, p1, r1)| {
                        sb.iter()
                            .map(move |&(q0, q1, r2)| segment_distance(p0, p1, q0, q1) - r1 - r2)
                    })
                    .collect::<Vec<_>>()
            })
            .fold(f64::INFINITY, f64::min);
        assert!(gap < 5e-3, "{names}: closest gap {gap}");
    }
}

#[test]
fn the_builtin_g1_is_the_files() {
    let builtin = Robot::builtin("g1").expect("built in");
    let files = g1();
    assert_eq!(builtin.config.joints, files.config.joints);
    assert_eq!(builtin.resolved(), files.resolved());
    assert_eq!(builtin.model.total_mass(), files.model.total_mass());
}
