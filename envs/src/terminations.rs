//! Terminations: anchor height and orientation errors (BeyondMimic; the paper's success
//! criterion), optional mean tracked-body distance (PHC/HOVER evaluation), non-foot contact
//! with the ground, and simulation health. Robot–robot contact never terminates.

use serde::{Deserialize, Serialize};

use crate::context::AgentStep;
use crate::error::{EnvsError, Result};
use crate::math::projected_gravity;

/// Termination thresholds; `null` disables a check.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TerminationConfig {
    /// `|z_ref − z|` of the anchor link above this (m) terminates; BeyondMimic 0.25.
    pub anchor_height: Option<f64>,
    /// `|g_z(ref) − g_z|` of the anchor's projected gravity above this terminates; 0.8.
    pub anchor_orientation: Option<f64>,
    /// Mean over tracked keypoints of `‖p_ref − p‖` above this (m) terminates; off by default
    /// (HOVER/PHC evaluation uses 0.5).
    pub mean_body_distance: Option<f64>,
    /// A ground force above this (N) on any non-foot link terminates; 1 N (HOVER's threshold).
    pub ground_contact: Option<f64>,
}

impl Default for TerminationConfig {
    fn default() -> Self {
        TerminationConfig {
            anchor_height: Some(0.25),
            anchor_orientation: Some(0.8),
            mean_body_distance: None,
            ground_contact: Some(1.0),
        }
    }
}

/// Why an agent terminated (logged as `termination/<name>`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum TerminationReason {
    /// Anchor height error.
    AnchorHeight,
    /// Anchor orientation error.
    AnchorOrientation,
    /// Mean body distance.
    BodyDistance,
    /// Non-foot ground contact.
    GroundContact,
    /// The physics became unhealthy.
    SimHealth,
}

impl TerminationReason {
    /// Every reason, in logging order.
    pub const ALL: [TerminationReason; 5] = [
        TerminationReason::AnchorHeight,
        TerminationReason::AnchorOrientation,
        TerminationReason::BodyDistance,
        TerminationReason::GroundContact,
        TerminationReason::SimHealth,
    ];
    /// Stable name.
    pub fn name(self) -> &'static str {
        match self {
            TerminationReason::AnchorHeight => "anchor_height",
            TerminationReason::AnchorOrientation => "anchor_orientation",
            TerminationReason::BodyDistance => "mean_body_distance",
            TerminationReason::GroundContact => "ground_contact",
            TerminationReason::SimHealth => "sim_health",
        }
    }
}

impl TerminationConfig {
    /// Checks ranges.
    pub fn validate(&self) -> Result<()> {
        let fields = [
            ("anchor_height", self.anchor_height),
            ("anchor_orientation", self.anchor_orientation),
            ("mean_body_distance", self.mean_body_distance),
            ("ground_contact", self.ground_contact),
        ];
        for (k, v) in fields {
            if let Some(v) = v
                && !(v.is_finite() && v > 0.0)
            {
                return Err(EnvsError::config(
                    format!("terminations.{k}"),
                    format!("must be finite and > 0 (or null), got {v}"),
                ));
            }
        }
        Ok(())
    }

    /// The first failed check of agent `a`, in [`TerminationReason::ALL`] order.
    pub fn check(&self, a: &AgentStep<'_>) -> Option<TerminationReason> {
        let sets = a.sets;
        let (s, r) = (
            &a.sim.link_pose[sets.anchor],
            &a.reference.link_pose[sets.anchor],
        );
        if let Some(th) = self.anchor_height
            && (r.translation.z - s.translation.z).abs() > th
        {
            return Some(TerminationReason::AnchorHeight);
        }
        if let Some(th) = self.anchor_orientation
            && (projected_gravity(&r.rotation).z - projected_gravity(&s.rotation).z).abs() > th
        {
            return Some(TerminationReason::AnchorOrientation);
        }
        if let Some(th) = self.mean_body_distance {
            let d = crate::rewards::mean_of(
                sets.tracked
                    .iter()
                    .map(|&k| (a.sim.keypoints[k] - a.reference.keypoints[k]).norm()),
            );
            if d > th {
                return Some(TerminationReason::BodyDistance);
            }
        }
        if let Some(th) = self.ground_contact
            && sets.non_foot.iter().any(|&l| a.ground_force[l].norm() > th)
        {
            return Some(TerminationReason::GroundContact);
        }
        None
    }
}
