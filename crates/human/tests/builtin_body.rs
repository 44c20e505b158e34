//! The built-in body: mesh topology, rig and shape space.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use interplay_human::skeleton::{JOINT_NAMES, PARENTS};
use interplay_human::{BodyModel, BodyPose, BuiltinBody};
use nalgebra::Vector3;
use std::collections::HashMap;

fn body() -> &'static BuiltinBody {
    BuiltinBody::shared()
}

#[test]
fn mesh_is_watertight_oriented_genus_zero() {
    let lbs = body().lbs();
    let (nv, nf) = (lbs.num_vertices(), lbs.faces.len());
    eprintln!("builtin body: {nv} vertices, {nf} faces");
    assert!((5000..9000).contains(&nv), "{nv} vertices");
    // Every directed edge appears once and its reverse once: closed and consistently oriented.
    let mut directed: HashMap<(u32, u32), usize> = HashMap::new();
    for f in &lbs.faces {
        for e in 0..3 {
            *directed.entry((f[e], f[(e + 1) % 3])).or_default() += 1;
        }
    }
    for (&(a, b), &n) in &directed {
        assert_eq!(n, 1, "directed edge {a}->{b} used {n} times");
        assert_eq!(directed.get(&(b, a)), Some(&1), "edge {a}-{b} is a border");
    }
    let edges = directed.len() / 2;
    assert_eq!(
        nv as i64 - edges as i64 + nf as i64,
        2,
        "Euler characteristic"
    );
    // Outward orientation: positive enclosed volume, roughly a person's (~60-80 litres).
    let vol: f64 = lbs
        .faces
        .iter()
        .map(|f| {
            let [a, b, c] = f.map(|i| lbs.v_template[i as usize]);
            a.dot(&b.cross(&c)) / 6.0
        })
        .sum();
    assert!((0.045..0.09).contains(&vol), "volume {vol} m^3");
}

#[test]
fn skeleton_matches_smpl_and_regressor_is_exact() {
    let lbs = body().lbs();
    assert_eq!(lbs.parents, PARENTS.to_vec());
    assert_eq!(JOINT_NAMES[21], "R_Wrist");
    let joints = body().rest_joints(&[]);
    for (j, (got, want)) in joints
        .iter()
        .zip(interplay_human::builtin_body::rest_joints())
        .enumerate()
    {
        assert!((got - want).norm() < 1e-8, "joint {j}: {got:?} vs {want:?}");
    }
    for (v, ws) in lbs.weights.iter().enumerate() {
        let s: f64 = ws.iter().map(|w| w.1).sum();
        assert!((s - 1.0).abs() < 1e-9, "vertex {v} weights sum {s}");
    }
}

#[test]
fn dimensions_are_human() {
    let b = body();
    let shaped = b.shaped(&[]);
    let (lo, hi) = shaped
        .vertices
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(v.y), h.max(v.y))
        });
    let height = hi - lo;
    assert!((1.65..1.75).contains(&height), "height {height}");
    let span = shaped
        .vertices
        .iter()
        .map(|v| v.x)
        .fold(f64::NEG_INFINITY, f64::max)
        * 2.0;
    assert!((1.55..1.8).contains(&span), "arm span {span}");
    // Each shape parameter changes the body, and in its stated direction.
    let tall = b.shaped(&[1.0]);
    let h_tall = tall
        .vertices
        .iter()
        .map(|v| v.y)
        .fold(f64::NEG_INFINITY, f64::max)
        - tall
            .vertices
            .iter()
            .map(|v| v.y)
            .fold(f64::INFINITY, f64::min);
    assert!(
        (h_tall / height - 1.04).abs() < 1e-6,
        "height +1 scales by 4%: {}",
        h_tall / height
    );
    let long_legs = b.rest_joints(&[0.0, 1.0]);
    let base = b.rest_joints(&[]);
    assert!(
        long_legs[7].y < base[7].y - 0.03,
        "longer legs lower the ankle"
    );
    let long_arms = b.rest_joints(&[0.0, 0.0, 1.0]);
    assert!(
        long_arms[20].x > base[20].x + 0.02,
        "longer arms move the wrist out"
    );
    let wide = b.rest_joints(&[0.0, 0.0, 0.0, 1.0]);
    assert!(wide[16].x > base[16].x + 0.02, "wider shoulders");
    for k in 0..8 {
        let mut beta = vec![0.0; 8];
        beta[k] = 1.0;
        let s = b.shaped(&beta);
        let moved = s
            .vertices
            .iter()
            .zip(&shaped.vertices)
            .map(|(a, c)| (a - c).norm())
            .fold(0.0, f64::max);
        assert!(moved > 0.01, "shape param {k} moves vertices by {moved}");
    }
}

#[test]
fn elbow_bend_moves_only_the_forearm() {
    let b = body();
    let mut pose = BodyPose::rest();
    pose.body[19 - 1] = Vector3::new(0.0, 1.2, 0.0); // right elbow
    let rest = b.skin(&[], &BodyPose::rest());
    let bent = b.skin(&[], &pose);
    let lbs = b.lbs();
    for (i, ws) in lbs.weights.iter().enumerate() {
        let on_right_forearm: f64 = ws
            .iter()
            .filter(|(j, _)| [19, 21, 23].contains(j))
            .map(|w| w.1)
            .sum();
        let d = (bent.vertices[i] - rest.vertices[i]).norm();
        if on_right_forearm == 0.0 {
            assert!(d < 1e-12, "vertex {i} moved {d} but has no forearm weight");
        }
    }
    let wrist = bent.joints[21];
    let expect = rest.joints[19]
        + nalgebra::Rotation3::from_scaled_axis(Vector3::new(0.0, 1.2, 0.0))
            * (rest.joints[21] - rest.joints[19]);
    assert!((wrist - expect).norm() < 1e-9);
}
