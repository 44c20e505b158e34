//! The paper's interaction-aware global reward r_int (§3.2): a team term for two agents,
//! each agent against all others for more ([`interaction_rewards`]).

use nalgebra::Vector3;
use serde::Deserialize;

use super::{ParamError, RewardTerm, positive};
use crate::context::{AgentStep, StepContext};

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

/// The two-agent interaction reward from the interaction keypoints of both agents, simulated
/// (`sim`) and reference (`reference`), each `[agent][keypoint]` (world frame): the pair case
/// of [`interaction_rewards`] (both agents get this value).
pub fn interaction_reward(
    sim: [&[Vector3<f64>]; 2],
    reference: [&[Vector3<f64>]; 2],
    p: &Interaction,
) -> f64 {
    let mut out = [0.0; 2];
    interaction_rewards(&sim, &reference, p, &mut out);
    out[0]
}

/// The interaction reward of every agent of a scene: `out[i]` is r_int over the keypoint
/// pairs `(u, v)` with `u` on agent `i` and `v` on any other agent, pooled into one softmax.
///
/// Why pooled per agent: the importance weights then pick, among all of an agent's
/// partners, the body parts that are close in the reference, so an agent is judged on the
/// interaction it takes part in (a bystander far from a hugging pair is judged on its own
/// spacing, not on the hug). Two agents share all their pairs, so both get the paper's team
/// value. An agent with no partner (or no keypoints) has nothing to mismatch: 1.
///
/// `sim`, `reference` and `out` have one entry per agent; pairs are evaluated once per
/// unordered pair of agents, lower agent index first, so the value does not depend on whose
/// reward it is.
pub fn interaction_rewards(
    sim: &[&[Vector3<f64>]],
    reference: &[&[Vector3<f64>]],
    p: &Interaction,
    out: &mut [f64],
) {
    let n = sim.len().min(reference.len()).min(out.len());
    // terms[lo][hi] (lo < hi): (reference distance, discrepancy E) of every pair (u of lo,
    // v of hi).
    let mut terms = vec![vec![Vec::new(); n]; n];
    for lo in 0..n {
        for hi in lo + 1..n {
            terms[lo][hi] = pair_terms([sim[lo], sim[hi]], [reference[lo], reference[hi]], p);
        }
    }
    for (i, o) in out.iter_mut().enumerate().take(n) {
        let mine = (0..n)
            .filter(|&j| j != i)
            .flat_map(|j| terms[i.min(j)][i.max(j)].iter());
        *o = softmax_reward(mine, p);
    }
}

/// `(‖Δref‖, E)` of every cross-agent keypoint pair of two agents, `u` of agent 0 outer.
fn pair_terms(
    sim: [&[Vector3<f64>]; 2],
    reference: [&[Vector3<f64>]; 2],
    p: &Interaction,
) -> Vec<(f64, f64)> {
    let mut pairs = Vec::with_capacity(sim[0].len() * sim[1].len());
    for u in 0..sim[0].len().min(reference[0].len()) {
        for v in 0..sim[1].len().min(reference[1].len()) {
            let ds = sim[0][u] - sim[1][v];
            let dr = reference[0][u] - reference[1][v];
            let mismatch = (ds - dr).norm();
            let e =
                0.5 * mismatch / ds.norm().max(p.d_min) + 0.5 * mismatch / dr.norm().max(p.d_min);
            pairs.push((dr.norm(), e));
        }
    }
    pairs
}

/// `exp(−σ_int Σ w E / Σ w)` with `w = exp(−‖Δref‖/σ_iw)`; 1 without pairs.
fn softmax_reward<'a>(pairs: impl Iterator<Item = &'a (f64, f64)> + Clone, p: &Interaction) -> f64 {
    let Some(dmin) = pairs.clone().map(|x| x.0).min_by(f64::total_cmp) else {
        return 1.0;
    };
    // Softmax with the smallest distance subtracted (the same weights, no underflow).
    let (num, den) = pairs.fold((0.0, 0.0), |(n, d), &(dist, e)| {
        let w = (-(dist - dmin) / p.sigma_iw).exp();
        (n + w * e, d + w)
    });
    (-p.sigma_int * num / den).exp()
}

impl RewardTerm for Interaction {
    fn compute(&self, ctx: &StepContext<'_>, out: &mut [f64]) {
        // Each agent's own interaction keypoints (the robots may differ).
        let pick = |a: &AgentStep<'_>, pts: &[Vector3<f64>]| {
            a.sets
                .interaction
                .iter()
                .map(|&i| pts[i])
                .collect::<Vec<_>>()
        };
        let sim: Vec<Vec<Vector3<f64>>> = ctx
            .agents
            .iter()
            .map(|a| pick(a, &a.sim.keypoints))
            .collect();
        let reference: Vec<Vec<Vector3<f64>>> = ctx
            .agents
            .iter()
            .map(|a| pick(a, &a.reference.keypoints))
            .collect();
        let sim: Vec<&[Vector3<f64>]> = sim.iter().map(Vec::as_slice).collect();
        let reference: Vec<&[Vector3<f64>]> = reference.iter().map(Vec::as_slice).collect();
        interaction_rewards(&sim, &reference, self, out);
    }
}
