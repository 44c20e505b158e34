//! The built-in interaction library: intended contacts per category, determinism, realism.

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
const EXPECT: [(&str, &[&str], &[&str], (f64, f64)); 8] = [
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
