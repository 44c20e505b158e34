//! Motion-tracking terms: HOVER's (kernel `exp(−e/σ)`, errors are means over bodies *and*
//! coordinates of squared differences) and BeyondMimic's (kernel `exp(−e/std²)`, errors are
//! means over bodies of squared norms).

use nalgebra::{UnitQuaternion, Vector3};
use serde::Deserialize;
use serde_json::{Map, Value};

use super::{ParamError, RewardTerm, mean, parse_params, positive};
use crate::context::{AgentStep, StepContext};
use crate::math::yaw_quat;

/// Which error a tracking term measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// HOVER: mean_j (q_ref − q)².
    HoverJointPos,
    /// HOVER: mean_j (q̇_ref − q̇)² (the paper's r_vel).
    HoverJointVel,
    /// HOVER: mean over tracked keypoints and xyz of (v_ref − v)².
    HoverBodyLinVel,
    /// HOVER: mean over tracked links and xyz of (ω_ref − ω)².
    HoverBodyAngVel,
    /// HOVER: mean over VR keypoints (hands, head) and xyz of (p_ref − p)² (world).
    HoverVrKeypoints,
    /// BeyondMimic: ‖p_ref_anchor − p_anchor‖² (world).
    BmAnchorPos,
    /// BeyondMimic: angle(q_ref_anchor, q_anchor)².
    BmAnchorOri,
    /// BeyondMimic: mean over tracked keypoints of ‖p_rel_ref − p‖² (reference re-anchored).
    BmBodyPos,
    /// BeyondMimic: mean over tracked links of angle(q_rel_ref, q)².
    BmBodyOri,
    /// BeyondMimic: mean over tracked keypoints of ‖v_ref − v‖² (world).
    BmBodyLinVel,
    /// BeyondMimic: mean over tracked links of ‖ω_ref − ω‖² (world).
    BmBodyAngVel,
}

/// The kernel family and its parameter name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kernel {
    /// `exp(−e / sigma)` (HOVER).
    Sigma,
    /// `exp(−e / std²)` (BeyondMimic).
    Std,
}

impl Quantity {
    /// The anchor's default kernel parameter (HOVER σ or BeyondMimic std).
    pub fn default_param(self) -> f64 {
        match self {
            Quantity::HoverJointPos => 0.5,
            Quantity::HoverJointVel => 1.0,
            Quantity::HoverBodyLinVel | Quantity::HoverBodyAngVel => 10.0,
            Quantity::HoverVrKeypoints => 0.03,
            Quantity::BmAnchorPos | Quantity::BmBodyPos => 0.3,
            Quantity::BmAnchorOri | Quantity::BmBodyOri => 0.4,
            Quantity::BmBodyLinVel => 1.0,
            // BeyondMimic writes 3.14 (not π); kept as published.
            #[allow(clippy::approx_constant)]
            Quantity::BmBodyAngVel => 3.14,
        }
    }

    /// The error of one agent.
    pub fn error(self, a: &AgentStep<'_>) -> f64 {
        let (s, r, sets) = (a.sim, a.reference, a.sets);
        let comp_sq = |x: &[Vector3<f64>], y: &[Vector3<f64>], idx: &[usize]| {
            mean(idx.iter().map(|&i| (x[i] - y[i]).norm_squared() / 3.0))
        };
        let norm_sq = |x: &[Vector3<f64>], y: &[Vector3<f64>], idx: &[usize]| {
            mean(idx.iter().map(|&i| (x[i] - y[i]).norm_squared()))
        };
        match self {
            Quantity::HoverJointPos => mean(s.q.iter().zip(&r.q).map(|(x, y)| (x - y).powi(2))),
            Quantity::HoverJointVel => mean(s.qd.iter().zip(&r.qd).map(|(x, y)| (x - y).powi(2))),
            Quantity::HoverBodyLinVel => comp_sq(&s.keypoint_vel, &r.keypoint_vel, &sets.tracked),
            Quantity::HoverBodyAngVel => {
                comp_sq(&s.link_angvel, &r.link_angvel, &sets.tracked_links)
            }
            Quantity::HoverVrKeypoints => comp_sq(&s.keypoints, &r.keypoints, &sets.vr),
            Quantity::BmAnchorPos => (s.link_pose[sets.anchor].translation.vector
                - r.link_pose[sets.anchor].translation.vector)
                .norm_squared(),
            Quantity::BmAnchorOri => s.link_pose[sets.anchor]
                .rotation
                .angle_to(&r.link_pose[sets.anchor].rotation)
                .powi(2),
            Quantity::BmBodyPos => {
                let rel = RelativeReference::new(a, sets.anchor);
                mean(
                    sets.tracked
                        .iter()
                        .map(|&k| (rel.point(&r.keypoints[k]) - s.keypoints[k]).norm_squared()),
                )
            }
            Quantity::BmBodyOri => {
                let rel = RelativeReference::new(a, sets.anchor);
                mean(sets.tracked_links.iter().map(|&l| {
                    rel.rotation(&r.link_pose[l].rotation)
                        .angle_to(&s.link_pose[l].rotation)
                        .powi(2)
                }))
            }
            Quantity::BmBodyLinVel => norm_sq(&s.keypoint_vel, &r.keypoint_vel, &sets.tracked),
            Quantity::BmBodyAngVel => norm_sq(&s.link_angvel, &r.link_angvel, &sets.tracked_links),
        }
    }
}

/// BeyondMimic's re-anchored reference: the reference moved so its anchor sits at the robot
/// anchor's xy (keeping the reference height) and turned by the yaw between the two anchors.
#[derive(Clone, Copy, Debug)]
pub struct RelativeReference {
    yaw: UnitQuaternion<f64>,
    ref_anchor: Vector3<f64>,
    target_anchor: Vector3<f64>,
}

impl RelativeReference {
    /// The re-anchoring of agent `a`'s reference onto its simulated anchor link.
    pub fn new(a: &AgentStep<'_>, anchor: usize) -> Self {
        let (sa, ra) = (&a.sim.link_pose[anchor], &a.reference.link_pose[anchor]);
        let yaw = yaw_quat(&(sa.rotation * ra.rotation.inverse()));
        let ref_anchor = ra.translation.vector;
        let target_anchor = Vector3::new(sa.translation.x, sa.translation.y, ref_anchor.z);
        RelativeReference {
            yaw,
            ref_anchor,
            target_anchor,
        }
    }
    /// A reference point moved into the re-anchored frame.
    pub fn point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.target_anchor + self.yaw * (p - self.ref_anchor)
    }
    /// A reference orientation turned into the re-anchored frame.
    pub fn rotation(&self, q: &UnitQuaternion<f64>) -> UnitQuaternion<f64> {
        self.yaw * q
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SigmaParams {
    sigma: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct StdParams {
    std: Option<f64>,
}

/// A tracking term `exp(−error / divisor)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackingTerm {
    /// What is measured.
    pub quantity: Quantity,
    /// The divisor: σ (HOVER) or std² (BeyondMimic).
    pub divisor: f64,
}

impl TrackingTerm {
    /// Builds from a parameter map (`sigma` for HOVER terms, `std` for BeyondMimic terms).
    pub fn build(
        quantity: Quantity,
        kernel: Kernel,
        p: &Map<String, Value>,
    ) -> Result<Self, ParamError> {
        let divisor = match kernel {
            Kernel::Sigma => {
                let v = parse_params::<SigmaParams>(p)?
                    .sigma
                    .unwrap_or(quantity.default_param());
                positive("sigma", v)?;
                v
            }
            Kernel::Std => {
                let v = parse_params::<StdParams>(p)?
                    .std
                    .unwrap_or(quantity.default_param());
                positive("std", v)?;
                v * v
            }
        };
        Ok(TrackingTerm { quantity, divisor })
    }
}

impl RewardTerm for TrackingTerm {
    fn compute(&self, ctx: &StepContext<'_>, out: &mut [f64]) {
        for (o, a) in out.iter_mut().zip(ctx.agents) {
            *o = (-self.quantity.error(a) / self.divisor).exp();
        }
    }
}

/// HOVER's `track_body_position_extended`:
/// `w_lower·exp(−mean_{lower,xyz} Δp² / σ_lower) + w_upper·exp(−mean_{upper,xyz} Δp² / σ_upper)`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BodyPosExtended {
    /// Lower-body divisor (m²); HOVER 0.5.
    pub sigma_lower: f64,
    /// Upper-body divisor (m²); HOVER 0.03.
    pub sigma_upper: f64,
    /// Lower-body weight; HOVER 0.5.
    pub lower_weight: f64,
    /// Upper-body weight; HOVER 1.0.
    pub upper_weight: f64,
}

impl Default for BodyPosExtended {
    fn default() -> Self {
        BodyPosExtended {
            sigma_lower: 0.5,
            sigma_upper: 0.03,
            lower_weight: 0.5,
            upper_weight: 1.0,
        }
    }
}

impl BodyPosExtended {
    pub(crate) fn validated(self) -> Result<Self, ParamError> {
        positive("sigma_lower", self.sigma_lower)?;
        positive("sigma_upper", self.sigma_upper)?;
        Ok(self)
    }
}

impl RewardTerm for BodyPosExtended {
    fn compute(&self, ctx: &StepContext<'_>, out: &mut [f64]) {
        for (o, a) in out.iter_mut().zip(ctx.agents) {
            let e =
                |idx: &[usize]| {
                    mean(idx.iter().map(|&i| {
                        (a.sim.keypoints[i] - a.reference.keypoints[i]).norm_squared() / 3.0
                    }))
                };
            *o = self.lower_weight * (-e(&a.sets.lower) / self.sigma_lower).exp()
                + self.upper_weight * (-e(&a.sets.upper) / self.sigma_upper).exp();
        }
    }
}
