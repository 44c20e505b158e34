//! The paper's contact reward and unexpected-contact penalty on non-foot links (§3.3), team
//! terms summed over the links of every agent (for N agents: the same sum over all N, given
//! to each; a link's force is the total of every other robot on it).

use serde::Deserialize;

use super::regularizers::ForceSource;
use super::{ParamError, RewardTerm, positive};
use crate::context::StepContext;

/// Reward of one expected-contact link with force magnitude `f` (N): `r_max` inside
/// `[f_min, f_max]`, `r_max / (1 + exp(κ (f_min − f)))` below, `r_max / (1 + exp(κ (f − f_max)))`
/// above.
pub fn expected_contact_reward(f: f64, f_min: f64, f_max: f64, kappa: f64, r_max: f64) -> f64 {
    if f < f_min {
        r_max / (1.0 + (kappa * (f_min - f)).exp())
    } else if f > f_max {
        r_max / (1.0 + (kappa * (f - f_max)).exp())
    } else {
        r_max
    }
}

/// Penalty of one unexpected-contact link: `1 / (1 + exp(−κ (f − τ)))`.
pub fn unexpected_contact_penalty(f: f64, tau: f64, kappa: f64) -> f64 {
    1.0 / (1.0 + (-kappa * (f - tau)).exp())
}

/// `r_con = Σ_i Σ_{b ∈ B_nf} ĉ_{i,b} · r_exp(F_{i,b})`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContactExpected {
    /// Lower end of the force band f_min (N).
    pub f_min: f64,
    /// Upper end of the force band f_max (N).
    pub f_max: f64,
    /// Sigmoid steepness κ (1/N).
    pub kappa: f64,
    /// Per-link maximum r_max.
    pub r_max: f64,
    /// Force source (default: the other robots).
    pub source: ForceSource,
}

impl Default for ContactExpected {
    fn default() -> Self {
        ContactExpected {
            f_min: 10.0,
            f_max: 200.0,
            kappa: 0.5,
            r_max: 1.0,
            source: ForceSource::Robot,
        }
    }
}

impl ContactExpected {
    pub(crate) fn validated(self) -> Result<Self, ParamError> {
        positive("f_min", self.f_min)?;
        positive("kappa", self.kappa)?;
        positive("r_max", self.r_max)?;
        if !(self.f_max.is_finite() && self.f_max >= self.f_min) {
            return Err(ParamError::at(
                "f_max",
                format!(
                    "must be finite and >= f_min ({}), got {}",
                    self.f_min, self.f_max
                ),
            ));
        }
        Ok(self)
    }
}

impl RewardTerm for ContactExpected {
    fn compute(&self, ctx: &StepContext<'_>, out: &mut [f64]) {
        let mut total = 0.0;
        for a in ctx.agents {
            for &b in a.sets.non_foot.iter().filter(|&&b| a.ref_contact[b]) {
                total += expected_contact_reward(
                    self.source.magnitude(a, b),
                    self.f_min,
                    self.f_max,
                    self.kappa,
                    self.r_max,
                );
            }
        }
        out.fill(total);
    }
}

/// `p_con = Σ_i Σ_{b ∈ B_nf} (1 − ĉ_{i,b}) · p_unexp(F_{i,b})`; give it a negative weight.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContactUnexpected {
    /// Force threshold τ (N).
    pub tau: f64,
    /// Sigmoid steepness κ (1/N).
    pub kappa: f64,
    /// Force source (default: the other robots).
    pub source: ForceSource,
}

impl Default for ContactUnexpected {
    fn default() -> Self {
        ContactUnexpected {
            tau: 15.0,
            kappa: 0.5,
            source: ForceSource::Robot,
        }
    }
}

impl ContactUnexpected {
    pub(crate) fn validated(self) -> Result<Self, ParamError> {
        positive("tau", self.tau)?;
        positive("kappa", self.kappa)?;
        Ok(self)
    }
}

impl RewardTerm for ContactUnexpected {
    fn compute(&self, ctx: &StepContext<'_>, out: &mut [f64]) {
        let mut total = 0.0;
        for a in ctx.agents {
            for &b in a.sets.non_foot.iter().filter(|&&b| !a.ref_contact[b]) {
                total +=
                    unexpected_contact_penalty(self.source.magnitude(a, b), self.tau, self.kappa);
            }
        }
        out.fill(total);
    }
}
