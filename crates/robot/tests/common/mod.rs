//! Helpers shared by the robot crate's test binaries (each uses some of them).

#![allow(dead_code)]

use interplay_robot::{KeypointSet, ROOT_DOF, RobotModel, Shape, perturb_root};
use nalgebra::{DMatrix, Isometry3, Translation3, UnitQuaternion, Vector3};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// A random root pose: x, y in ±1 m at height `z`, any orientation.
pub fn random_root(rng: &mut ChaCha8Rng, z: f64) -> Isometry3<f64> {
    let t = Vector3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), z);
    let axis = Vector3::new(
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
    );
    Isometry3::from_parts(
        Translation3::from(t),
        UnitQuaternion::from_scaled_axis(axis),
    )
}

/// Joint positions drawn uniformly inside the limits.
pub fn random_q(model: &RobotModel, rng: &mut ChaCha8Rng) -> Vec<f64> {
    let (lo, hi) = model.position_limits();
    lo.iter()
        .zip(&hi)
        .map(|(&l, &h)| rng.random_range(l..h))
        .collect()
}

pub fn stacked(
    model: &RobotModel,
    kps: &KeypointSet,
    root: &Isometry3<f64>,
    q: &[f64],
) -> Vec<f64> {
    model
        .keypoint_positions(kps, root, q)
        .expect("positions")
        .iter()
        .flat_map(|p| [p.x, p.y, p.z])
        .collect()
}

/// Central differences over `[δt, δθ (root frame), δq]`, applied with `perturb_root`.
pub fn finite_difference(
    model: &RobotModel,
    kps: &KeypointSet,
    root: &Isometry3<f64>,
    q: &[f64],
) -> DMatrix<f64> {
    let h = 1e-6;
    let n = ROOT_DOF + model.dof();
    let mut jac = DMatrix::zeros(3 * kps.len(), n);
    for c in 0..n {
        let eval = |sign: f64| {
            let mut delta = [0.0; 6];
            let mut q2 = q.to_vec();
            if c < ROOT_DOF {
                delta[c] = sign * h;
            } else {
                q2[c - ROOT_DOF] += sign * h;
            }
            stacked(model, kps, &perturb_root(root, &delta), &q2)
        };
        let (plus, minus) = (eval(1.0), eval(-1.0));
        for r in 0..plus.len() {
            jac[(r, c)] = (plus[r] - minus[r]) / (2.0 * h);
        }
    }
    jac
}

/// Lowest world z of a collision shape at `pose` (the shape frame).
pub fn lowest_z(shape: &Shape, pose: &Isometry3<f64>) -> f64 {
    let r = pose.rotation.to_rotation_matrix();
    let r = r.matrix();
    let z = pose.translation.vector.z;
    match *shape {
        Shape::Sphere { radius } => z - radius,
        Shape::Capsule {
            radius,
            half_height,
        } => z - r[(2, 2)].abs() * half_height - radius,
        Shape::Cylinder {
            radius,
            half_height,
        } => {
            let c = r[(2, 2)];
            z - c.abs() * half_height - radius * (1.0 - c * c).max(0.0).sqrt()
        }
        Shape::Box { half_extents } => {
            z - (0..3)
                .map(|i| r[(2, i)].abs() * half_extents[i])
                .sum::<f64>()
        }
    }
}
