//! Contact detection: exact triangle distance vs. parry, face pairs and penetration on
//! simple closed meshes with known answers.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use interplay_human::contact::{ContactDetector, MeshTopology};
use interplay_human::tri_dist::triangle_distance;
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rapier3d::parry::math::{Pose, Vector as PVec};
use rapier3d::parry::shape::Triangle;

type V3 = Vector3<f64>;

#[test]
fn triangle_distance_agrees_with_parry() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let tri = |rng: &mut rand_chacha::ChaCha8Rng, off: f64| -> [V3; 3] {
        std::array::from_fn(|_| {
            V3::new(
                rng.random_range(-1.0..1.0) + off,
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            )
        })
    };
    let p = |v: &V3| PVec::new(v.x as f32, v.y as f32, v.z as f32);
    let mut checked = 0;
    for k in 0..400 {
        let a = tri(&mut rng, 0.0);
        let b = tri(&mut rng, (k % 4) as f64 * 0.7);
        let ours = triangle_distance(&a, &b);
        let (ta, tb) = (
            Triangle::new(p(&a[0]), p(&a[1]), p(&a[2])),
            Triangle::new(p(&b[0]), p(&b[1]), p(&b[2])),
        );
        let theirs = rapier3d::parry::query::distance(&Pose::IDENTITY, &ta, &Pose::IDENTITY, &tb)
            .unwrap()
            .distance as f64;
        assert!(
            (ours - theirs).abs() < 2e-4,
            "case {k}: ours {ours} parry {theirs}"
        );
        checked += usize::from(ours > 0.0);
    }
    assert!(checked > 100, "too few separated cases: {checked}");
}

/// A closed axis-aligned box mesh (12 faces, outward normals) with all faces labelled `label`.
fn cube(half: f64) -> (Vec<V3>, MeshTopology) {
    let v: Vec<V3> = (0..8)
        .map(|i| {
            V3::new(
                if i & 1 == 0 { -half } else { half },
                if i & 2 == 0 { -half } else { half },
                if i & 4 == 0 { -half } else { half },
            )
        })
        .collect();
    let quads = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let faces: Vec<[u32; 3]> = quads
        .iter()
        .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
        .collect();
    let n = faces.len();
    (v, MeshTopology::new(faces, vec![3; n], 8))
}

#[test]
fn boxes_report_pairs_and_penetration() {
    let (v, topo) = cube(0.5);
    let mut det = ContactDetector::new(topo.clone(), topo, 0.01);
    let shifted = |dx: f64| {
        v.iter()
            .map(|p| p + V3::new(dx, 0.0, 0.0))
            .collect::<Vec<_>>()
    };
    // 2 cm gap: nothing.
    let far = det.detect(&v, &shifted(1.02));
    assert!(far.pairs.is_empty());
    // 5 mm gap: within eps, faces +x of A and -x of B (2 triangles each) are paired, no penetration.
    let near = det.detect(&v, &shifted(1.005));
    assert!(near.pairs.len() >= 4, "{:?}", near.pairs);
    assert_eq!(near.intersecting, 0);
    assert_eq!(near.penetration, 0.0);
    assert!(near.touches(&[3], &[3]));
    // A smaller box B (half 0.4) at x = 0.8: its four vertices at x = 0.4 are inside A, 0.1
    // from A's surface (closest features: A's ±y/±z faces and edges); A's vertices are outside B.
    let small: Vec<V3> = v.iter().map(|p| p * 0.8 + V3::new(0.8, 0.0, 0.0)).collect();
    let deep = det.detect(&v, &small);
    assert!(deep.intersecting > 0);
    assert!(
        (deep.penetration - 0.1).abs() < 1e-9,
        "penetration {}",
        deep.penetration
    );
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let (v, topo) = cube(0.5);
    let mut det = ContactDetector::new(topo.clone(), topo, 0.01);
    let err = det.try_detect(&v[..7], &v).unwrap_err().to_string();
    assert!(
        err.contains("mesh A") && err.contains("7 vertices"),
        "{err}"
    );
    let err = det.try_detect(&v, &v[..5]).unwrap_err().to_string();
    assert!(err.contains("mesh B") && err.contains("has 8"), "{err}");
    let mut nan = v.clone();
    nan[3].y = f64::NAN;
    let err = det.try_detect(&v, &nan).unwrap_err().to_string();
    assert!(err.contains("vertex 3 is not finite"), "{err}");
    assert_eq!(det.candidates(&v[..2], &v), 0);
    // The detector still works after rejected input.
    assert!(det.try_detect(&v, &v).unwrap().intersecting > 0);
    let err = MeshTopology::try_new(vec![[0, 1, 9]], vec![0], 8)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("face 0") && err.contains("8 vertices"),
        "{err}"
    );
    let err = MeshTopology::try_new(vec![[0, 1, 2]], vec![], 8)
        .unwrap_err()
        .to_string();
    assert!(err.contains("0 face labels for 1 faces"), "{err}");
}
