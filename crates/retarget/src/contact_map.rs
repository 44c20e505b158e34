//! Harmanoid's contact-aware steps: SMPL body part → robot link table, per-link contact
//! masks, and the relative root-pose optimisation of agent 0 (`paper.md` §2.4–2.5).
//!
//! # SMPL part → robot link table
//!
//! A face's part is its dominant skinning joint (the joint that moves it), so joint `j`
//! stands for the segment *after* it: `L_Hip` skins the thigh, `L_Knee` the shin, ... Which
//! link carries each part is robot data: `smpl_part_links` in the robot config (for the H1,
//! `assets/robots/h1/h1.yaml`).
//!
//! # Root-pose offset
//!
//! One constant offset for the whole clip, applied to agent 0 as a rigid motion about its
//! pelvis `o_t` in each frame: `x′ = R(Δθ)(x − o_t) + o_t + Δp` (a *composed* rotation, not an
//! axis-angle sum). For each contact face pair `(f_i, f_j)` with centroids `c_i` (agent 0) and
//! `c_j` (agent 1) on the robot-shaped meshes and `n_j` the outward normal of `f_j`:
//!
//! ```text
//! L = mean_pairs ‖x′(c_i) − c_j‖² + w_pen · mean_pairs max(0, −n_j·(x′(c_i) − c_j))²
//! ∂x′/∂Δp = I,   ∂x′/∂Δθ = −[R(Δθ)(c_i − o_t)]× J_l(Δθ)
//! ```
//!
//! The second term pushes penetrating contact points out along the partner's surface
//! normal. With [`RootDofs::Planar`] (the default) only `Δp_x, Δp_y` and the yaw `Δθ_z`
//! move, so both robots keep their feet on the floor; [`RootDofs::Full`] frees all six.

use crate::error::{Result, RetargetError};
use crate::so3::{exp, left_jacobian, skew};
use interplay_core::optim::Adam;
use interplay_robot::Robot;
use nalgebra::{UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

type V3 = Vector3<f64>;

/// Link index per SMPL part (SMPL order) for `robot`: its config's `smpl_part_links`.
pub fn part_links(robot: &Robot) -> Result<Vec<usize>> {
    let links = &robot.resolved().smpl_part_links;
    if links.is_empty() {
        return Err(RetargetError::param(
            "robot.smpl_part_links",
            format!(
                "robot `{}` has no smpl_part_links in its config; contact masks need the \
                 link of every SMPL body part",
                robot.config.name
            ),
        ));
    }
    Ok(links.clone())
}

/// Per-frame multi-hot contact masks `[agent][frame][link]` from face-pair contacts; each
/// agent's robot has its own part → link table and link count.
pub fn contact_masks(
    contacts: &[Vec<(u32, u32)>],
    face_part: [&[u8]; 2],
    part_link: [&[usize]; 2],
    num_links: [usize; 2],
) -> [Vec<Vec<bool>>; 2] {
    let mut masks = num_links.map(|n| vec![vec![false; n]; contacts.len()]);
    for (t, pairs) in contacts.iter().enumerate() {
        for &(fa, fb) in pairs {
            for (agent, face) in [(0usize, fa), (1, fb)] {
                if let Some(&part) = face_part[agent].get(face as usize) {
                    masks[agent][t][part_link[agent][part as usize]] = true;
                }
            }
        }
    }
    masks
}

/// Which root-offset components move.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RootDofs {
    /// `Δp_x, Δp_y, Δθ_z`: the robots stay on the floor.
    Planar,
    /// All of `Δp` and `Δθ` (the paper's 6 parameters).
    Full,
}

/// Root-offset optimisation settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RootOffsetParams {
    /// Adam learning rate.
    pub lr: f64,
    /// Iterations.
    pub iterations: usize,
    /// Weight of the penetration term.
    pub penetration_weight: f64,
    /// Free components.
    pub dofs: RootDofs,
    /// Upper bound on the contact pairs used (uniform stride subsampling beyond it).
    pub max_pairs: usize,
}

impl Default for RootOffsetParams {
    fn default() -> Self {
        Self {
            lr: 0.005,
            iterations: 300,
            penetration_weight: 1.0,
            dofs: RootDofs::Planar,
            max_pairs: 20_000,
        }
    }
}

/// One contact face pair on the robot-shaped meshes.
#[derive(Debug, Clone, Copy)]
pub struct ContactPoint {
    /// Agent 0's face centroid.
    pub a: V3,
    /// Agent 1's face centroid.
    pub b: V3,
    /// Outward unit normal of agent 1's face.
    pub normal_b: V3,
    /// Agent 0's pelvis in that frame (rotation pivot).
    pub pivot: V3,
}

/// A rigid offset `(Δp, Δθ)` of agent 0.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RootOffset {
    /// Translation offset (m, world).
    pub dp: [f64; 3],
    /// Rotation offset (axis-angle, world; composed on the left about the pelvis).
    pub dtheta: [f64; 3],
}

impl RootOffset {
    /// No offset.
    pub fn zero() -> Self {
        Self {
            dp: [0.0; 3],
            dtheta: [0.0; 3],
        }
    }

    /// The rotation `R(Δθ)`.
    pub fn rotation(&self) -> UnitQuaternion<f64> {
        exp(&V3::from(self.dtheta))
    }

    /// Applies the offset to a point of a frame whose pelvis is `pivot`.
    pub fn apply(&self, x: &V3, pivot: &V3) -> V3 {
        self.rotation() * (x - pivot) + pivot + V3::from(self.dp)
    }
}

/// Loss and gradient `[∂/∂Δp, ∂/∂Δθ]` of the root-offset objective.
pub fn offset_loss_grad(points: &[ContactPoint], x: &[f64; 6], w_pen: f64) -> (f64, [f64; 6]) {
    let dp = V3::new(x[0], x[1], x[2]);
    let th = V3::new(x[3], x[4], x[5]);
    let r = exp(&th);
    let jl = left_jacobian(&th);
    let n = points.len().max(1) as f64;
    let (mut loss, mut gp, mut gt) = (0.0, V3::zeros(), V3::zeros());
    for c in points {
        let ru = r * (c.a - c.pivot);
        let d = ru + c.pivot + dp - c.b;
        let mut g = d * (2.0 / n);
        loss += d.norm_squared() / n;
        let s = c.normal_b.dot(&d);
        if s < 0.0 {
            loss += w_pen * s * s / n;
            g += c.normal_b * (2.0 * w_pen * s / n);
        }
        gp += g;
        // ∂(R u)/∂θ = −[R u]× J_l(θ)
        gt += -(skew(&ru) * jl).tr_mul(&g);
    }
    (loss, [gp.x, gp.y, gp.z, gt.x, gt.y, gt.z])
}

/// Optimises the offset (zero when there are no contacts).
pub fn optimize_offset(
    points: &[ContactPoint],
    params: &RootOffsetParams,
) -> (RootOffset, f64, f64) {
    let mut x = [0.0; 6];
    let (initial, _) = offset_loss_grad(points, &x, params.penetration_weight);
    if points.is_empty() {
        return (RootOffset::zero(), 0.0, 0.0);
    }
    let free: [bool; 6] = match params.dofs {
        RootDofs::Planar => [true, true, false, false, false, true],
        RootDofs::Full => [true; 6],
    };
    let mut adam = Adam::new(6, params.lr);
    for _ in 0..params.iterations {
        let (_, mut g) = offset_loss_grad(points, &x, params.penetration_weight);
        for (gi, f) in g.iter_mut().zip(free) {
            if !f {
                *gi = 0.0;
            }
        }
        adam.step(&mut x, &g);
    }
    let (fin, _) = offset_loss_grad(points, &x, params.penetration_weight);
    (
        RootOffset {
            dp: [x[0], x[1], x[2]],
            dtheta: [x[3], x[4], x[5]],
        },
        initial,
        fin,
    )
}

/// Every `k`-th element so that at most `max` remain.
pub fn subsample<T: Copy>(items: &[T], max: usize) -> Vec<T> {
    if items.len() <= max || max == 0 {
        return items.to_vec();
    }
    let stride = items.len().div_ceil(max);
    items.iter().step_by(stride).copied().collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn points() -> Vec<ContactPoint> {
        (0..12)
            .map(|i| {
                let f = i as f64;
                let a = V3::new(0.3 + 0.05 * f.sin(), 0.1 * f.cos(), 1.0 + 0.03 * f);
                let b = a + V3::new(0.08 + 0.01 * f.cos(), -0.02, 0.01 * f.sin());
                ContactPoint {
                    a,
                    b,
                    normal_b: V3::new(1.0, 0.1 * f.sin(), 0.0).normalize(),
                    pivot: V3::new(0.0, 0.02 * f, 1.0),
                }
            })
            .collect()
    }

    #[test]
    fn gradient_matches_finite_differences() {
        let pts = points();
        let x = [0.05, -0.02, 0.01, 0.1, -0.2, 0.3];
        let (_, g) = offset_loss_grad(&pts, &x, 3.0);
        let h = 1e-6;
        for i in 0..6 {
            let (mut xp, mut xm) = (x, x);
            xp[i] += h;
            xm[i] -= h;
            let fd = (offset_loss_grad(&pts, &xp, 3.0).0 - offset_loss_grad(&pts, &xm, 3.0).0)
                / (2.0 * h);
            assert!((fd - g[i]).abs() < 1e-7, "component {i}: {fd} vs {}", g[i]);
        }
    }

    #[test]
    fn recovers_a_known_planar_offset() {
        // Agent 1's points are agent 0's moved by a known yaw about the pelvis and a shift.
        let truth = RootOffset {
            dp: [0.07, -0.04, 0.0],
            dtheta: [0.0, 0.0, 0.12],
        };
        let pts: Vec<ContactPoint> = points()
            .into_iter()
            .map(|mut c| {
                c.b = truth.apply(&c.a, &c.pivot);
                c.normal_b = V3::zeros();
                c
            })
            .collect();
        let params = RootOffsetParams {
            iterations: 2000,
            lr: 0.002,
            ..RootOffsetParams::default()
        };
        let (off, l0, l1) = optimize_offset(&pts, &params);
        assert!(l1 < 1e-3 * l0, "{l1} vs {l0}");
        for i in 0..3 {
            assert!((off.dp[i] - truth.dp[i]).abs() < 5e-3, "{off:?}");
            assert!((off.dtheta[i] - truth.dtheta[i]).abs() < 2e-2, "{off:?}");
        }
        assert_eq!(off.dp[2], 0.0, "planar keeps z");
    }

    #[test]
    fn masks_follow_the_table() {
        let robot = Robot::h1();
        let model = &robot.model;
        let links = part_links(&robot).expect("table");
        let face_a = [16u8, 9];
        let face_b = [22u8, 1];
        let masks = contact_masks(
            &[vec![(0, 0)], vec![], vec![(1, 1)]],
            [&face_a, &face_b],
            [&links, &links],
            [model.links.len(); 2],
        );
        let l = |n: &str| model.link_index(n).expect("link");
        assert!(masks[0][0][l("left_shoulder_yaw_link")] && masks[1][0][l("left_elbow_link")]);
        assert!(masks[0][1].iter().all(|m| !m));
        assert!(masks[0][2][l("torso_link")] && masks[1][2][l("left_hip_pitch_link")]);
        assert_eq!(masks[0][0].iter().filter(|m| **m).count(), 1);
    }

    #[test]
    fn a_mixed_pair_maps_each_person_through_its_own_robot() {
        let (h1, g1) = (Robot::h1(), Robot::builtin("g1").expect("G1"));
        let (lh, lg) = (part_links(&h1).expect("H1"), part_links(&g1).expect("G1"));
        // A face of each person's SMPL part 16 (L_Shoulder) touch.
        let (face_a, face_b) = ([16u8], [16u8]);
        let masks = contact_masks(
            &[vec![(0, 0)]],
            [&face_a, &face_b],
            [&lh, &lg],
            [h1.model.links.len(), g1.model.links.len()],
        );
        assert_eq!(masks[0][0].len(), h1.model.links.len());
        assert_eq!(masks[1][0].len(), g1.model.links.len());
        assert!(masks[0][0][lh[16]] && masks[1][0][lg[16]]);
        // Both configs map L_Shoulder to their own `left_shoulder_yaw_link`, at different
        // link indices.
        assert_eq!(h1.model.links[lh[16]].name, "left_shoulder_yaw_link");
        assert_eq!(g1.model.links[lg[16]].name, "left_shoulder_yaw_link");
        assert_ne!(lh[16], lg[16]);
    }

    #[test]
    fn subsample_bounds_the_count() {
        let v: Vec<usize> = (0..10).collect();
        assert_eq!(subsample(&v, 4), vec![0, 3, 6, 9]);
        assert_eq!(subsample(&v, 20).len(), 10);
    }
}
