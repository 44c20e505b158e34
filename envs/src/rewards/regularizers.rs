//! Regularizers and penalties (group `regularization`; give them negative weights).

use serde::Deserialize;

use super::{ParamError, RewardTerm, positive};
use crate::context::{AgentStep, StepContext};

/// Which joints a term covers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum JointSubset {
    /// Every joint.
    #[default]
    All,
    /// The robot config's lower-body joints.
    Lower,
    /// The robot config's upper-body joints.
    Upper,
}

fn joints<'a>(a: &'a AgentStep<'_>, subset: JointSubset) -> Box<dyn Iterator<Item = usize> + 'a> {
    match subset {
        JointSubset::All => Box::new(0..a.sets.n_joints),
        JointSubset::Lower => Box::new(a.sets.lower_joints.iter().copied()),
        JointSubset::Upper => Box::new(a.sets.upper_joints.iter().copied()),
    }
}

fn per_agent(ctx: &StepContext<'_>, out: &mut [f64], f: impl Fn(&AgentStep<'_>) -> f64) {
    for (o, a) in out.iter_mut().zip(ctx.agents) {
        *o = f(a);
    }
}

/// `Σ_j (a_t − a_{t−1})²` over a joint subset (BeyondMimic `action_rate_l2`; HOVER splits it
/// into lower/upper terms).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct ActionRate {
    /// Joints covered (`all`, `lower`, `upper`).
    pub joints: JointSubset,
}

impl ActionRate {
    pub(crate) fn validated(self) -> Result<Self, ParamError> {
        Ok(self)
    }
}

impl RewardTerm for ActionRate {
    fn compute(&self, ctx: &StepContext<'_>, out: &mut [f64]) {
        per_agent(ctx, out, |a| {
            joints(a, self.joints)
                .map(|j| (a.action[j] - a.last_action[j]).powi(2))
                .sum()
        });
    }
}

/// `Σ_j τ_j²` (N² m²; HOVER `penalize_torques`).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct TorquesL2 {
    /// Joints covered.
    pub joints: JointSubset,
}

impl TorquesL2 {
    pub(crate) fn validated(self) -> Result<Self, ParamError> {
        Ok(self)
    }
}

impl RewardTerm for TorquesL2 {
    fn compute(&self, ctx: &StepContext<'_>, out: &mut [f64]) {
        per_agent(ctx, out, |a| {
            joints(a, self.joints).map(|j| a.torques[j].powi(2)).sum()
        });
    }
}

/// `Σ_j max(l'_j − q_j, 0) + max(q_j − u'_j, 0)` (rad) with soft limits
/// `[m − r·h, m + r·h]`, `m` the range midpoint, `h` its half width, `r = soft_ratio`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct JointLimitsPenalty {
    /// Fraction of the range that is free of penalty (1 = the hard limits).
    pub soft_ratio: f64,
}

impl Default for JointLimitsPenalty {
    fn default() -> Self {
        JointLimitsPenalty { soft_ratio: 0.9 }
    }
}

impl JointLimitsPenalty {
    pub(crate) fn validated(self) -> Result<Self, ParamError> {
        positive("soft_ratio", self.soft_ratio)?;
        Ok(self)
    }
}

impl RewardTerm for JointLimitsPenalty {
    fn compute(&self, ctx: &StepContext<'_>, out: &mut [f64]) {
        per_agent(ctx, out, |a| {
            let l = a.limits;
            a.sim
                .q
                .iter()
                .enumerate()
                .filter(|(j, _)| l.lower[*j].is_finite() && l.upper[*j].is_finite())
                .map(|(j, q)| {
                    let (m, h) = (
                        (l.lower[j] + l.upper[j]) / 2.0,
                        (l.upper[j] - l.lower[j]) / 2.0 * self.soft_ratio,
                    );
                    (m - h - q).max(0.0) + (q - m - h).max(0.0)
                })
                .sum()
        });
    }
}

/// 1 on the step an agent terminates (not on time-outs), else 0.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Termination {}

impl Termination {
    pub(crate) fn validated(self) -> Result<Self, ParamError> {
        Ok(self)
    }
}

impl RewardTerm for Termination {
    fn compute(&self, ctx: &StepContext<'_>, out: &mut [f64]) {
        per_agent(ctx, out, |a| f64::from(u8::from(a.terminated)));
    }
    fn needs_state(&self) -> bool {
        false
    }
}

/// Where a contact force comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ForceSource {
    /// The ground only.
    #[default]
    Ground,
    /// The other robots only (the total force of every other robot).
    Robot,
    /// Ground and the other robots (vector sum).
    All,
}

impl ForceSource {
    /// The force magnitude on `link` of agent `a` (N).
    pub fn magnitude(self, a: &AgentStep<'_>, link: usize) -> f64 {
        match self {
            ForceSource::Ground => a.ground_force[link].norm(),
            ForceSource::Robot => a.robot_force[link].norm(),
            ForceSource::All => (a.ground_force[link] + a.robot_force[link]).norm(),
        }
    }
}

/// Number of non-foot links with a contact force above `threshold` (BeyondMimic
/// `undesired_contacts`; here ground contacts by default so intended touches are free).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct UndesiredContacts {
    /// Force threshold (N).
    pub threshold: f64,
    /// Force source.
    pub source: ForceSource,
}

impl Default for UndesiredContacts {
    fn default() -> Self {
        UndesiredContacts {
            threshold: 1.0,
            source: ForceSource::Ground,
        }
    }
}

impl UndesiredContacts {
    pub(crate) fn validated(self) -> Result<Self, ParamError> {
        positive("threshold", self.threshold)?;
        Ok(self)
    }
}

impl RewardTerm for UndesiredContacts {
    fn compute(&self, ctx: &StepContext<'_>, out: &mut [f64]) {
        per_agent(ctx, out, |a| {
            a.sets
                .non_foot
                .iter()
                .filter(|&&l| self.source.magnitude(a, l) > self.threshold)
                .count() as f64
        });
    }
}
