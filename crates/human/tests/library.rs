//! The built-in interaction library: intended contacts per category, determinism, realism.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::needless_range_loop)]

use interplay_human::clip::TwoPersonClip;
use interplay_human::contact::{ContactDetector, DEFAULT_EPS, FrameContacts, MeshTopology};
use interplay_human::library::{CATEGORIES, generate};
use interplay_human::skeleton::part_joints;
use interplay_human::{BodyModel, BuiltinBody};

fn contacts(clip: &TwoPersonClip) -> Vec<FrameContacts> {
    let body = BuiltinBody::shared();
    let topo = MeshTopology::of_body(body);
    let mut det = ContactDetector::new(topo.clone(), topo, DEFAULT_EPS);
    let shaped = [
        body.shaped(&clip.persons[0].betas),
        body.shaped(&clip.persons[1].betas),
    ];
    (0..clip.num_frames())
        .map(|t| {
            let a = body.pose(&shaped[0], &clip.persons[0].frames[t]);
            let b = body.pose(&shaped[1], &clip.persons[1].frames[t]);
            det.detect(&a.vertices, &b.vertices)
        })
        .collect()
}

fn joints(parts: &[&str]) -> Vec<u8> {
    parts
        .iter()
        .flat_map(|p| part_joints(p).iter().copied())
        .collect()
}

/// (category, parts of A, parts of B, fraction window where contact must occur, whether the
/// first frames must be contact-free).
type Expect = (
    &'static str,
    &'static [&'static str],
    &'static [&'static str],
    (f64, f64),
);
const EXPECT: [Expect; 8] = [
    (
        "hug",
        &["left_hand", "right_hand", "left_forearm", "right_forearm"],
        &["torso"],
        (0.45, 0.65),
    ),
    ("handshake", &["right_hand"], &["right_hand"], (0.45, 0.62)),
    ("high_five", &["right_hand"], &["left_hand"], (0.49, 0.51)),
    (
        "linked_arms",
        &["right_forearm", "right_upper_arm", "right_hand"],
        &["left_forearm", "left_upper_arm", "left_hand"],
        (0.4, 0.8),
    ),
    (
        "shoulder_to_shoulder",
        &["right_upper_arm", "torso", "right_forearm"],
        &["left_upper_arm", "torso", "left_forearm"],
        (0.45, 0.7),
    ),
    (
        "dance_holding_hands",
        &["right_hand"],
        &["left_hand"],
        (0.3, 0.85),
    ),
    (
        "push",
        &["left_hand", "right_hand"],
        &["torso"],
        (0.38, 0.46),
    ),
    ("pat_on_back", &["right_hand"], &["torso"], (0.49, 0.51)),
];

#[test]
fn every_category_makes_its_intended_contacts() {
    let mut failures = Vec::new();
    for (c, name) in CATEGORIES.iter().enumerate() {
        let (cat, pa, pb, (lo, hi)) = EXPECT[c];
        assert_eq!(cat, *name);
        let clip = generate(0, c, 0, Some(4.0)).expect("clip");
        let fc = contacts(&clip);
        let n = fc.len();
        let (ja, jb) = (joints(pa), joints(pb));
        let summary: Vec<String> = fc
            .iter()
            .enumerate()
            .filter(|(t, _)| t % 6 == 0)
            .map(|(t, f)| format!("{t}:{}/{:.3}", f.pairs.len(), f.penetration))
            .collect();
        eprintln!("{name}: {}", summary.join(" "));
        let window = (lo * n as f64).floor() as usize..=(hi * n as f64).ceil() as usize;
        let touching = window.clone().filter(|&t| fc[t].touches(&ja, &jb)).count();
        if touching * 2 < window.clone().count() {
            failures.push(format!(
                "{name}: intended contact in {touching} of frames {window:?}; parts mid-clip: {:?}",
                fc[n / 2].parts
            ));
        }
        if let Some(f) = fc[..3].iter().find(|f| !f.pairs.is_empty()) {
            failures.push(format!(
                "{name}: contact in the first frames: {:?}",
                f.parts
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Feet on the floor, smooth joint paths, joint angles in range, no arm–body
/// self-intersection, for one short clip per category.
#[test]
fn clips_look_like_people() {
    use interplay_human::contact::MeshTopology;
    let body = BuiltinBody::shared();
    let lbs = body.lbs();
    let face_joint = lbs.dominant_face_joints();
    let subset = |joints: &[u8]| -> MeshTopology {
        let keep: Vec<usize> = (0..lbs.faces.len())
            .filter(|&f| joints.contains(&face_joint[f]))
            .collect();
        MeshTopology::new(
            keep.iter().map(|&f| lbs.faces[f]).collect(),
            keep.iter().map(|&f| face_joint[f]).collect(),
            lbs.num_vertices(),
        )
    };
    let arms = subset(&[18, 19, 20, 21, 22, 23]);
    let trunk = subset(&[0, 3, 6, 9, 1, 2, 4, 5]);
    // Joint limits (rad) on the rotation angle: spine, neck/head, hips, knees, ankles, collars,
    // shoulders, elbows, wrists.
    let limit = |j: usize| match j {
        3 | 6 | 9 => 0.35,
        12 | 15 => 0.9,
        1 | 2 => 1.2,
        4 | 5 => 2.3,
        7 | 8 | 10 | 11 => 0.8,
        13 | 14 => 0.3,
        16 | 17 => 2.6,
        18 | 19 => 2.6,
        _ => 0.5,
    };
    for c in 0..CATEGORIES.len() {
        let clip = generate(11, c, 2, Some(3.0)).unwrap();
        let mut det = ContactDetector::new(arms.clone(), trunk.clone(), 0.0);
        det.penetration = false;
        for p in &clip.persons {
            let shaped = body.shaped(&p.betas);
            let mut prev: Vec<Vec<nalgebra::Vector3<f64>>> = Vec::new();
            for (t, f) in p.frames.iter().enumerate() {
                let s = body.pose(&shaped, f);
                let floor = s.vertices.iter().map(|v| v.z).fold(f64::INFINITY, f64::min);
                assert!(
                    floor.abs() < 0.012,
                    "{} frame {t}: lowest point at {floor} m",
                    clip.name
                );
                for (j, r) in f.body.iter().enumerate() {
                    assert!(
                        r.norm() <= limit(j + 1),
                        "{} frame {t}: joint {} at {} rad",
                        clip.name,
                        j + 1,
                        r.norm()
                    );
                }
                for k in [4usize, 5] {
                    assert!(
                        f.body[k - 1].x >= 0.0,
                        "{} frame {t}: knee {k} bends forwards",
                        clip.name
                    );
                }
                let hit = det.detect(&s.vertices, &s.vertices);
                assert!(
                    hit.intersecting == 0,
                    "{} frame {t}: arm intersects own body: {:?}",
                    clip.name,
                    hit.parts
                );
                prev.push(s.joints.clone());
                if prev.len() >= 3 {
                    let n = prev.len();
                    let dt = 1.0 / clip.fps;
                    for j in 0..22 {
                        let acc = (prev[n - 1][j] - prev[n - 2][j] * 2.0 + prev[n - 3][j]).norm()
                            / (dt * dt);
                        assert!(
                            acc < 60.0,
                            "{} frame {t}: joint {j} acceleration {acc} m/s^2",
                            clip.name
                        );
                    }
                }
            }
        }
    }
}
