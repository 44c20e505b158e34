//! Rigging of the built-in body: skinning weights, joint regressor and shape directions.

use super::layout::{Primitive, Skin};
use crate::skeleton::PARENTS;
use nalgebra::{Matrix4, Vector3, Vector4};

/// Length over which a limb's weight ramps from its parent joint to its own (m).
const RAMP: f64 = 0.05;
/// Vertices used to regress each joint.
const REGRESSOR_K: usize = 40;

/// Skinning weights: each vertex follows the primitive it lies on.
pub fn skin_weights(prims: &[Primitive], verts: &[Vector3<f64>]) -> Vec<Vec<(u32, f64)>> {
    verts
        .iter()
        .map(|v| {
            let prim = prims
                .iter()
                .min_by(|a, b| a.sdf(v).total_cmp(&b.sdf(v)))
                .expect("the body has primitives");
            let mut w = [0.0; 24];
            match prim.skin {
                Skin::Spine => spine_weights(v.y, &mut w),
                Skin::Limb {
                    owner,
                    parent,
                    next,
                    split,
                } => {
                    let (t, _) = prim.project(v);
                    let len = prim.length();
                    let up = (t * len / RAMP).min(1.0);
                    w[parent] += 1.0 - up;
                    w[owner] += up;
                    if let Some(n) = next.filter(|_| split < 1.0) {
                        let k = (((t - split) * len / RAMP) * 0.5 + 0.5).clamp(0.0, 1.0);
                        let moved = w[owner] * k;
                        w[owner] -= moved;
                        w[n] += moved;
                    }
                }
            }
            w.iter()
                .enumerate()
                .filter(|(_, x)| **x > 1e-9)
                .map(|(j, &x)| (j as u32, x))
                .collect()
        })
        .collect()
}

/// Torso weights interpolated by height along pelvis–spine1–spine2–spine3.
fn spine_weights(y: f64, w: &mut [f64; 24]) {
    let j = super::layout::rest_joints();
    let chain = [0usize, 3, 6, 9];
    if y <= j[0].y {
        w[0] = 1.0;
        return;
    }
    for pair in chain.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        if y <= j[b].y {
            let t = (y - j[a].y) / (j[b].y - j[a].y);
            w[a] = 1.0 - t;
            w[b] = t;
            return;
        }
    }
    w[9] = 1.0;
}

/// For each joint, minimum-norm affine weights on its nearest vertices that reproduce the
/// joint exactly: `Σ w_i v_i = J`, `Σ w_i = 1`.
pub fn joint_regressor(
    verts: &[Vector3<f64>],
    joints: &[Vector3<f64>; 24],
) -> Vec<Vec<(u32, f64)>> {
    joints
        .iter()
        .map(|j| {
            let mut idx: Vec<usize> = (0..verts.len()).collect();
            idx.sort_by(|&a, &b| {
                (verts[a] - j)
                    .norm_squared()
                    .total_cmp(&(verts[b] - j).norm_squared())
            });
            idx.truncate(REGRESSOR_K);
            let cols: Vec<Vector4<f64>> = idx.iter().map(|&i| verts[i].push(1.0)).collect();
            let gram: Matrix4<f64> = cols.iter().map(|c| c * c.transpose()).sum();
            let inv = gram.try_inverse().unwrap_or_else(Matrix4::identity);
            let target = j.push(1.0);
            let mut lambda = inv * target;
            // One step of iterative refinement: the gram matrix can be poorly conditioned.
            let got: Vector4<f64> = cols.iter().map(|c| c * c.dot(&lambda)).sum();
            lambda += inv * (target - got);
            idx.iter()
                .zip(&cols)
                .map(|(&i, c)| (i as u32, c.dot(&lambda)))
                .collect()
        })
        .collect()
}

/// Linear shape directions, row-major `(V, 3, 8)`, in the order of [`super::SHAPE_PARAMS`].
pub fn shape_dirs(
    verts: &[Vector3<f64>],
    weights: &[Vec<(u32, f64)>],
    joints: &[Vector3<f64>; 24],
) -> Vec<f64> {
    let k = super::SHAPE_PARAMS.len();
    let mut out = vec![0.0; verts.len() * 3 * k];
    for (i, (v, ws)) in verts.iter().zip(weights).enumerate() {
        let dirs = vertex_dirs(v, ws, joints);
        for (c, comp) in (0..3).flat_map(|c| (0..k).map(move |kk| (c, kk))) {
            out[(i * 3 + c) * k + comp] = dirs[comp][c];
        }
    }
    out
}

fn smoothstep(a: f64, b: f64, x: f64) -> f64 {
    let t = ((x - a) / (b - a)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

fn vertex_dirs(v: &Vector3<f64>, ws: &[(u32, f64)], j: &[Vector3<f64>; 24]) -> [Vector3<f64>; 8] {
    let sx = v.x.signum();
    let (hip_y, sh_x) = (j[1].y, j[16].x);
    let height = v * 0.04;
    let leg = Vector3::new(0.0, 0.05 * (v.y - hip_y).min(0.0), 0.0);
    let arm = Vector3::new(0.05 * sx * (v.x.abs() - sh_x).max(0.0), 0.0, 0.0);
    let shoulder = Vector3::new(
        0.03 * sx * (v.x.abs() / sh_x).min(1.0) * smoothstep(0.15, 0.35, v.y),
        0.0,
        0.0,
    );
    let girth: Vector3<f64> = ws
        .iter()
        .map(|&(jj, w)| radial(v, jj as usize, j) * (0.08 * w))
        .sum();
    let torso = Vector3::new(0.0, 0.05 * v.y.clamp(0.0, j[12].y), 0.0);
    let hip = Vector3::new(
        0.025 * sx * (v.x.abs() / j[1].x).min(1.0) * (1.0 - smoothstep(-0.05, 0.15, v.y)),
        0.0,
        0.0,
    );
    let head_w: f64 = ws.iter().filter(|(jj, _)| *jj == 15).map(|(_, w)| w).sum();
    let head = (v - j[15]) * (0.08 * head_w);
    [height, leg, arm, shoulder, girth, torso, hip, head]
}

/// Offset of `v` from the bone of joint `jj` (joint → its child, or a vertical spine axis).
fn radial(v: &Vector3<f64>, jj: usize, j: &[Vector3<f64>; 24]) -> Vector3<f64> {
    let child = (0..24).find(|&c| PARENTS[c] == jj as i32 && !matches!(c, 1 | 2 | 13 | 14));
    let (a, b) = match child {
        Some(c) if !matches!(jj, 0 | 3 | 6 | 9) => (j[jj], j[c]),
        _ => (Vector3::new(0.0, -1.0, 0.0), Vector3::new(0.0, 1.0, 0.0)),
    };
    let ab = b - a;
    let t = ((v - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
    v - (a + ab * t)
}
