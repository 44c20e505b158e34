//! Harmanoid's root-offset objective evaluated on the robots themselves (our addition).
//!
//! The paper optimises agent 0's root offset on robot-shaped SMPL meshes
//! ([`crate::contact_map`]). H1's collision shapes differ from that mesh (its torso is a
//! 14 cm deep box), so after the keypoint fit we refine the same rigid planar offset of robot
//! 0 — `Δx, Δy` and a yaw `ψ` about its own pelvis `o_t` — on the robots' collision shapes:
//!
//! ```text
//! L = mean_{contact frames} mean_{intended link pairs} max(d_ab, 0)²
//!   + w_pen · mean_frames Σ_{shape pairs} max(−d, 0)²
//! ∂d/∂Δ = −n₁,   ∂d/∂ψ = −n₁ · (ẑ × (p₁ − o_t))
//! ```
//!
//! with `d` the signed distance between two shapes, `p₁` the witness point on robot 0's shape
//! and `n₁` its normal towards robot 1 (parry). Shape pairs farther than `search` apart at the
//! start are never considered, which bounds the cost.

use crate::collide::CollisionSet;
use crate::context::{PreparedClip, RetargetContext};
use crate::error::Result;
use crate::motion_fit::RobotMotion;
use crate::quality::{both_part_links, intended_link_pairs};
use interplay_core::optim::Adam;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

type V3 = Vector3<f64>;

/// Settings of the robot-level refinement.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RefineParams {
    /// Iterations (0 disables the refinement).
    pub iterations: usize,
    /// Adam learning rate.
    pub lr: f64,
    /// Weight of the penetration term.
    pub penetration_weight: f64,
    /// Shape pairs farther apart than this at the start are ignored (m).
    pub search: f64,
}

impl Default for RefineParams {
    fn default() -> Self {
        Self {
            iterations: 150,
            lr: 0.004,
            penetration_weight: 20.0,
            search: 0.25,
        }
    }
}

/// The precomputed refinement problem.
pub struct Refinement<'a> {
    /// Robot 0's and robot 1's collision shapes.
    shapes: [&'a CollisionSet; 2],
    /// Per frame: robot 0 and robot 1 link poses.
    poses: Vec<[Vec<Isometry3<f64>>; 2]>,
    /// Per frame: candidate `(shape of robot 0, shape of robot 1)` pairs.
    candidates: Vec<Vec<(usize, usize)>>,
    /// Per frame: intended `(link of robot 0, link of robot 1)` pairs.
    intended: Vec<Vec<(usize, usize)>>,
    w_pen: f64,
    contact_frames: usize,
}

/// The rigid planar transform about `pivot` for `x = [Δx, Δy, ψ]`.
pub fn planar(x: &[f64; 3], pivot: &V3) -> Isometry3<f64> {
    let r = UnitQuaternion::from_axis_angle(&V3::z_axis(), x[2]);
    Isometry3::from_parts(Translation3::from(pivot + V3::new(x[0], x[1], 0.0)), r)
        * Isometry3::translation(-pivot.x, -pivot.y, -pivot.z)
}

impl<'a> Refinement<'a> {
    /// Builds the problem for the fitted motions.
    pub fn new(
        ctx: &'a RetargetContext,
        clip: &PreparedClip,
        motions: &[RobotMotion; 2],
        params: &RefineParams,
    ) -> Result<Self> {
        let [ma, mb] = ctx.robots().map(|r| &r.model);
        let [pl_a, pl_b] = both_part_links(ctx)?;
        let shapes = [ctx.shapes(0), ctx.shapes(1)];
        let (mut poses, mut candidates, mut intended) = (Vec::new(), Vec::new(), Vec::new());
        for t in 0..motions[0].frames() {
            let pa = ma.fk(&motions[0].root(t), motions[0].q_at(t, ma.dof()))?;
            let pb = mb.fk(&motions[1].root(t), motions[1].q_at(t, mb.dof()))?;
            let spheres_b: Vec<(V3, f64)> = (0..shapes[1].shapes.len())
                .map(|i| shapes[1].bounding_sphere(&pb, i))
                .collect();
            let mut cand = Vec::new();
            for ia in 0..shapes[0].shapes.len() {
                let (ca, ra) = shapes[0].bounding_sphere(&pa, ia);
                for (ib, (cb, rb)) in spheres_b.iter().enumerate() {
                    if (ca - cb).norm() - ra - rb < params.search {
                        cand.push((ia, ib));
                    }
                }
            }
            let links = clip
                .contacts
                .get(t)
                .map(|p| intended_link_pairs(ctx, p, [&pl_a, &pl_b]))
                .unwrap_or_default();
            intended.push(links.into_iter().collect());
            candidates.push(cand);
            poses.push([pa, pb]);
        }
        let contact_frames = intended
            .iter()
            .filter(|l: &&Vec<(usize, usize)>| !l.is_empty())
            .count();
        Ok(Self {
            shapes,
            poses,
            candidates,
            intended,
            w_pen: params.penetration_weight,
            contact_frames,
        })
    }

    /// Loss and gradient with respect to `[Δx, Δy, ψ]`.
    pub fn loss_grad(&self, x: &[f64; 3]) -> (f64, [f64; 3]) {
        let (mut loss, mut g) = (0.0, [0.0; 3]);
        let frames = self.poses.len().max(1) as f64;
        let shift = V3::new(x[0], x[1], 0.0);
        let mut add = |scale: f64, value: f64, p1: &V3, n1: &V3, pivot: &V3, dvalue: f64| {
            loss += scale * value;
            // ∂d/∂Δ = −n₁ (robot 0 moves towards n₁ → d shrinks); ∂d/∂ψ likewise via ẑ × r.
            let lever = V3::z().cross(&(p1 - pivot - shift));
            g[0] += scale * dvalue * -n1.x;
            g[1] += scale * dvalue * -n1.y;
            g[2] += scale * dvalue * -n1.dot(&lever);
        };
        for (t, [pa, pb]) in self.poses.iter().enumerate() {
            let pivot = pa[0].translation.vector;
            let tf = planar(x, &pivot);
            let moved: Vec<Isometry3<f64>> = pa.iter().map(|p| tf * p).collect();
            for &(ia, ib) in &self.candidates[t] {
                if let Some((d, p1, n1)) =
                    self.shapes[0].signed_contact(&moved, ia, self.shapes[1], pb, ib, 0.0)
                    && d < 0.0
                {
                    add(self.w_pen / frames, d * d, &p1, &n1, &pivot, 2.0 * d);
                }
            }
            let links = &self.intended[t];
            if links.is_empty() {
                continue;
            }
            let scale = 1.0 / (self.contact_frames.max(1) as f64 * links.len() as f64);
            for &(la, lb) in links {
                let best = self.link_contact(&moved, pb, la, lb, t);
                if let Some((d, p1, n1)) = best
                    && d > 0.0
                {
                    add(scale, d * d, &p1, &n1, &pivot, 2.0 * d);
                }
            }
        }
        (loss, g)
    }

    /// The closest shape pair between link `la` of robot 0 and `lb` of robot 1.
    fn link_contact(
        &self,
        pa: &[Isometry3<f64>],
        pb: &[Isometry3<f64>],
        la: usize,
        lb: usize,
        t: usize,
    ) -> Option<(f64, V3, V3)> {
        let _ = t;
        let (sa, sb) = (&self.shapes[0].shapes, &self.shapes[1].shapes);
        let mut best: Option<(f64, V3, V3)> = None;
        for ia in (0..sa.len()).filter(|&i| sa[i].link == la) {
            for ib in (0..sb.len()).filter(|&i| sb[i].link == lb) {
                if let Some(c) = self.shapes[0].signed_contact(pa, ia, self.shapes[1], pb, ib, 10.0)
                    && best.is_none_or(|b| c.0 < b.0)
                {
                    best = Some(c);
                }
            }
        }
        best
    }

    /// Runs Adam and returns the offset with the loss before and after.
    pub fn optimize(&self, params: &RefineParams) -> ([f64; 3], f64, f64) {
        let mut x = [0.0; 3];
        let (l0, _) = self.loss_grad(&x);
        let mut best = (l0, x);
        let mut adam = Adam::new(3, params.lr);
        for _ in 0..params.iterations {
            let (l, g) = self.loss_grad(&x);
            if l < best.0 {
                best = (l, x);
            }
            adam.step(&mut x, &g);
        }
        let (l, _) = self.loss_grad(&x);
        if l < best.0 {
            best = (l, x);
        }
        (best.1, l0, best.0)
    }
}

/// Applies a planar offset to robot 0's motion (about its own pelvis each frame).
pub fn apply_planar(m: &mut RobotMotion, x: &[f64; 3]) {
    let r = UnitQuaternion::from_axis_angle(&V3::z_axis(), x[2]);
    for (p, q) in m.root_pos.iter_mut().zip(m.root_rot.iter_mut()) {
        *p += V3::new(x[0], x[1], 0.0);
        *q = r * *q;
    }
}
