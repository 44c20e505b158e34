//! The paper's interaction-aware global reward r_int (§3.2), a team term.

use nalgebra::Vector3;
use serde::Deserialize;

use super::{ParamError, RewardTerm, positive};
use crate::context::StepContext;

/// `r_int = exp(−σ_int Σ_{u,v} w(u,v) E(u,v))` over the cross-agent pairs of interaction
/// keypoints, with softmax weights `w ∝ exp(−‖Δref‖/σ_iw)` and the symmetric relative
/// discrepancy `E = ½‖Δsim−Δref‖/max(‖Δsim‖, d_min) + ½‖Δsim−Δref‖/max(‖Δref‖, d_min)`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Interaction {
    /// Importance temperature σ_iw (m).
    pub sigma_iw: f64,
    /// Sharpness σ_int (dimensionless multiplier).
    pub sigma_int: f64,
    /// Denominator guard d_min (m).
    pub d_min: f64,
}

impl Default for Interaction {
    fn default() -> Self {
        Interaction {
            sigma_iw: 0.1,
            sigma_int: 2.0,
            d_min: 0.03,
        }
    }
}

impl Interaction {
    pub(crate) fn validated(self) -> Result<Self, ParamError> {
        positive("sigma_iw", self.sigma_iw)?;
        positive("sigma_int", self.sigma_int)?;
        positive("d_min", self.d_min)?;
        Ok(self)
    }
}

/// The interaction reward from the interaction keypoints of both agents, simulated (`sim`) and
/// reference (`reference`), each `[agent][keypoint]` (world frame).
pub fn interaction_reward(
    sim: [&[Vector3<f64>]; 2],
    reference: [&[Vector3<f64>]; 2],
    p: &Interaction,
) -> f64 {
    let mut pairs = Vec::with_capacity(sim[0].len() * sim[1].len());
    for u in 0..sim[0].len() {
        for v in 0..sim[1].len() {
            let ds = sim[0][u] - sim[1][v];
            let dr = reference[0][u] - reference[1][v];
            let mismatch = (ds - dr).norm();
            let e =
                0.5 * mismatch / ds.norm().max(p.d_min) + 0.5 * mismatch / dr.norm().max(p.d_min);
            pairs.push((dr.norm(), e));
        }
    }
    let Some(dmin) = pairs.iter().map(|x| x.0).min_by(f64::total_cmp) else {
        return 1.0;
    };
    // Softmax with the smallest distance subtracted (the same weights, no underflow).
    let (num, den) = pairs.iter().fold((0.0, 0.0), |(n, d), &(dist, e)| {
        let w = (-(dist - dmin) / p.sigma_iw).exp();
        (n + w * e, d + w)
    });
    (-p.sigma_int * num / den).exp()
}

impl RewardTerm for Interaction {
    fn compute(&self, ctx: &StepContext<'_>, out: &mut [f64; 2]) {
        let idx = &ctx.sets.interaction;
        let pick = |pts: &[Vector3<f64>]| idx.iter().map(|&i| pts[i]).collect::<Vec<_>>();
        let [a0, a1] = &ctx.agents;
        let (s0, s1) = (pick(&a0.sim.keypoints), pick(&a1.sim.keypoints));
        let (r0, r1) = (pick(&a0.reference.keypoints), pick(&a1.reference.keypoints));
        let r = interaction_reward([&s0, &s1], [&r0, &r1], self);
        *out = [r, r];
    }
}
