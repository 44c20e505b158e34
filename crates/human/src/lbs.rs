//! Linear blend skinning with shape and pose blend shapes (the SMPL function).
//!
//! Steps (see the SMPL paper / `smplx/lbs.py`):
//! 1. `v_shaped = v_template + Σ_k β_k shapedirs[:, :, k]`
//! 2. `J = J_regressor · v_shaped`
//! 3. `R_j = Rodrigues(θ_j)`
//! 4. `v_posed = v_shaped + posedirs · concat_{j≥1} vec_rowmajor(R_j − I)`
//! 5. `G_j = G_parent(j) · [R_j | J_j − J_parent(j)]` (root: `[R_0 | J_0]`)
//! 6. `A_j = [G_j.R | G_j.t − G_j.R · J_j]`
//! 7. `v_i = Σ_j w_ij A_j [v_posed,i; 1] + trans`

use crate::error::{HumanError, Result};
use crate::rotation::rodrigues;
use nalgebra::{Matrix3, Vector3};

/// A linear-blend-skinned body model in SMPL layout (f64, metres, the model's own rest frame).
#[derive(Debug, Clone)]
pub struct LbsModel {
    /// Rest vertices `(V)`.
    pub v_template: Vec<Vector3<f64>>,
    /// Shape blend shapes, row-major `(V, 3, num_betas)`.
    pub shapedirs: Vec<f64>,
    /// Number of shape parameters.
    pub num_betas: usize,
    /// Pose blend shapes, row-major `(V, 3, 9·(J−1))`; `None` when all zero.
    pub posedirs: Option<Vec<f64>>,
    /// Joint regressor rows: per joint, the `(vertex, weight)` non-zeros.
    pub j_regressor: Vec<Vec<(u32, f64)>>,
    /// Skinning weights: per vertex, the `(joint, weight)` non-zeros.
    pub weights: Vec<Vec<(u32, f64)>>,
    /// Parent of each joint (−1 for the root); parents precede children.
    pub parents: Vec<i32>,
    /// Triangles (vertex indices, counter-clockwise seen from outside).
    pub faces: Vec<[u32; 3]>,
}

/// A body with its shape applied: shaped rest vertices and rest joints.
#[derive(Debug, Clone)]
pub struct ShapedBody {
    /// `v_shaped`.
    pub vertices: Vec<Vector3<f64>>,
    /// Rest joints `J(β)`.
    pub joints: Vec<Vector3<f64>>,
}

/// Output of skinning: posed vertices and joints in the world (translation applied).
#[derive(Debug, Clone)]
pub struct Skinned {
    /// Posed vertices.
    pub vertices: Vec<Vector3<f64>>,
    /// Posed joints (`G_j` translations + `trans`).
    pub joints: Vec<Vector3<f64>>,
}

impl LbsModel {
    /// Number of vertices.
    pub fn num_vertices(&self) -> usize {
        self.v_template.len()
    }

    /// Number of joints.
    pub fn num_joints(&self) -> usize {
        self.parents.len()
    }

    /// Checks sizes, index ranges and parent order; `context` names the source in errors.
    pub fn validate(&self, context: &str) -> Result<()> {
        let (v, j) = (self.num_vertices(), self.num_joints());
        let bad = |m: String| Err(HumanError::invalid(context, m));
        if self.shapedirs.len() != v * 3 * self.num_betas {
            return bad(format!(
                "shapedirs has {} values, expected V·3·{}",
                self.shapedirs.len(),
                self.num_betas
            ));
        }
        if let Some(p) = &self.posedirs
            && p.len() != v * 3 * 9 * (j - 1)
        {
            return bad(format!(
                "posedirs has {} values, expected V·3·9·(J−1)",
                p.len()
            ));
        }
        if self.j_regressor.len() != j || self.weights.len() != v {
            return bad("J_regressor / weights sizes disagree with joints / vertices".into());
        }
        for (i, &p) in self.parents.iter().enumerate() {
            if (i == 0) != (p < 0) || p >= i as i32 {
                return bad(format!(
                    "joint {i} has parent {p}: parents must precede children"
                ));
            }
        }
        let vmax = v as u32;
        if let Some(f) = self.faces.iter().position(|f| f.iter().any(|&k| k >= vmax)) {
            return bad(format!("face {f} indexes a vertex ≥ {v}"));
        }
        if self
            .weights
            .iter()
            .flatten()
            .any(|&(jj, _)| jj as usize >= j)
            || self.j_regressor.iter().flatten().any(|&(vv, _)| vv >= vmax)
        {
            return bad("weights or J_regressor index out of range".into());
        }
        Ok(())
    }

    /// Steps 1–2: shaped rest vertices and joints for `betas` (missing betas count as 0,
    /// extra betas are ignored).
    pub fn shape(&self, betas: &[f64]) -> ShapedBody {
        let k = self.num_betas;
        let nb = betas.len().min(k);
        let vertices: Vec<Vector3<f64>> = self
            .v_template
            .iter()
            .enumerate()
            .map(|(i, t)| {
                let mut v = *t;
                for c in 0..3 {
                    let row = &self.shapedirs[(i * 3 + c) * k..(i * 3 + c) * k + nb];
                    v[c] += row.iter().zip(betas).map(|(s, b)| s * b).sum::<f64>();
                }
                v
            })
            .collect();
        let joints = self.regress(&vertices);
        ShapedBody { vertices, joints }
    }

    /// Rest joints `J = J_regressor · vertices`.
    pub fn regress(&self, vertices: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
        self.j_regressor
            .iter()
            .map(|row| row.iter().map(|&(v, w)| vertices[v as usize] * w).sum())
            .collect()
    }

    /// Steps 3–7 for a shaped body. `rotations` are per-joint axis-angles; joints beyond
    /// `rotations.len()` are unrotated.
    pub fn pose(
        &self,
        body: &ShapedBody,
        rotations: &[Vector3<f64>],
        trans: &Vector3<f64>,
    ) -> Skinned {
        let rots: Vec<Matrix3<f64>> = (0..self.num_joints())
            .map(|j| rotations.get(j).map_or_else(Matrix3::identity, rodrigues))
            .collect();
        let posed = self.pose_blend(&body.vertices, &rots);
        let (g_rot, g_t) = self.chain(&body.joints, &rots);
        let a_t: Vec<Vector3<f64>> = (0..g_rot.len())
            .map(|j| g_t[j] - g_rot[j] * body.joints[j])
            .collect();
        let vertices = posed
            .iter()
            .zip(&self.weights)
            .map(|(v, ws)| {
                let mut m = Matrix3::zeros();
                let mut t = Vector3::zeros();
                for &(j, w) in ws {
                    m += g_rot[j as usize] * w;
                    t += a_t[j as usize] * w;
                }
                m * v + t + trans
            })
            .collect();
        let joints = g_t.iter().map(|t| t + trans).collect();
        Skinned { vertices, joints }
    }

    /// Shape then pose in one call.
    pub fn skin(&self, betas: &[f64], rotations: &[Vector3<f64>], trans: &Vector3<f64>) -> Skinned {
        self.pose(&self.shape(betas), rotations, trans)
    }

    /// Step 4: pose blend shapes.
    fn pose_blend(&self, shaped: &[Vector3<f64>], rots: &[Matrix3<f64>]) -> Vec<Vector3<f64>> {
        let Some(pd) = &self.posedirs else {
            return shaped.to_vec();
        };
        let mut feature = Vec::with_capacity(9 * (rots.len() - 1));
        for r in &rots[1..] {
            let d = r - Matrix3::identity();
            for row in 0..3 {
                for col in 0..3 {
                    feature.push(d[(row, col)]);
                }
            }
        }
        let p = feature.len();
        shaped
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let mut out = *v;
                for c in 0..3 {
                    let row = &pd[(i * 3 + c) * p..(i * 3 + c + 1) * p];
                    out[c] += row.iter().zip(&feature).map(|(a, b)| a * b).sum::<f64>();
                }
                out
            })
            .collect()
    }

    /// Step 5: global joint rotations and translations (before `trans`).
    pub fn chain(
        &self,
        joints: &[Vector3<f64>],
        rots: &[Matrix3<f64>],
    ) -> (Vec<Matrix3<f64>>, Vec<Vector3<f64>>) {
        let n = self.num_joints();
        let mut g_rot = Vec::with_capacity(n);
        let mut g_t: Vec<Vector3<f64>> = Vec::with_capacity(n);
        for j in 0..n {
            let p = self.parents[j];
            if p < 0 {
                g_rot.push(rots[j]);
                g_t.push(joints[j]);
            } else {
                let p = p as usize;
                let r: Matrix3<f64> = g_rot[p] * rots[j];
                g_t.push(g_rot[p] * (joints[j] - joints[p]) + g_t[p]);
                g_rot.push(r);
            }
        }
        (g_rot, g_t)
    }

    /// The joint with the largest skinning weight for each vertex.
    pub fn dominant_vertex_joints(&self) -> Vec<u8> {
        self.weights
            .iter()
            .map(|ws| {
                ws.iter()
                    .max_by(|a, b| a.1.total_cmp(&b.1))
                    .map_or(0, |&(j, _)| j as u8)
            })
            .collect()
    }

    /// The dominant joint of each face: the joint with the largest summed weight over its
    /// three vertices.
    pub fn dominant_face_joints(&self) -> Vec<u8> {
        let mut acc = vec![0.0; self.num_joints()];
        self.faces
            .iter()
            .map(|f| {
                acc.iter_mut().for_each(|a| *a = 0.0);
                for &v in f {
                    for &(j, w) in &self.weights[v as usize] {
                        acc[j as usize] += w;
                    }
                }
                acc.iter()
                    .enumerate()
                    .max_by(|a, b| a.1.total_cmp(b.1))
                    .map_or(0, |(j, _)| j as u8)
            })
            .collect()
    }
}
