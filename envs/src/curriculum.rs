//! The paper's tracking-proficiency curriculum (§3.4) as a module.
//!
//! Definition chosen here (the paper leaves it open, see `docs/rewards.md`): once per update
//! (a training iteration; the learner calls [`crate::InteractionEnv::update_curriculum`]),
//! `s = k̄_vel / k*`, where `k̄_vel = mean r^vel / γ^vel` is the mean over the steps and agents
//! since the last update of the joint-velocity tracking kernel (the term's value without weight
//! and scale) and `k*` the `proficiency` threshold. `α = 1` if `s < 1`, else `1/√s`. Tracking
//! scales are multiplied by α and interaction and contact scales by 1/α, compounding across
//! updates and clamped to `[min_tracking_scale, 1]` and `[1, max_interaction_scale]`.
//!
//! Our addition, off by default: with `max_fall_share` set, an update whose finished episodes
//! ended in a fall more often than that moves nothing (`α = 1`), so the interaction and
//! contact terms grow only while the pair stays up.
//!
//! Also ours, off by default: `solo_iterations` trains the first updates with robot–robot
//! collisions off (each robot as if alone, like the single-robot baselines), then with them.

use serde::{Deserialize, Serialize};

use crate::error::{EnvsError, Result};
use crate::rewards::RewardGroup;

/// Curriculum settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CurriculumConfig {
    /// Whether the scales change at all (off: every scale stays 1).
    pub enabled: bool,
    /// Instance name of the joint-velocity tracking term whose kernel measures proficiency.
    pub velocity_term: String,
    /// Kernel value k* at which tracking counts as proficient (s = 1).
    pub proficiency: f64,
    /// Lower clamp of the tracking scale.
    pub min_tracking_scale: f64,
    /// Upper clamp of the interaction and contact scale.
    pub max_interaction_scale: f64,
    /// The scales move only when at most this share of the episodes that finished since the
    /// last update ended in a fall (`None`: whatever the falls).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_fall_share: Option<f64>,
    /// The first this many updates (training iterations) run with robot–robot collisions off,
    /// so that each robot learns to balance on its own before it can lean on its partner
    /// (`None`: collisions as `sim.robot_collision` says from the start). Independent of
    /// `enabled`, which concerns the scales only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub solo_iterations: Option<u64>,
}

impl Default for CurriculumConfig {
    fn default() -> Self {
        CurriculumConfig {
            enabled: true,
            velocity_term: "joint_vel".into(),
            proficiency: 0.8,
            min_tracking_scale: 0.25,
            max_interaction_scale: 4.0,
            max_fall_share: None,
            solo_iterations: None,
        }
    }
}

/// The curriculum state: one scale for tracking terms, one for interaction and contact terms.
#[derive(Clone, Debug, PartialEq)]
pub struct Curriculum {
    /// Settings.
    pub config: CurriculumConfig,
    /// Current scale of `tracking` terms (γ_k, relative to the configured weights).
    pub tracking_scale: f64,
    /// Current scale of `interaction` and `contact` terms.
    pub interaction_scale: f64,
    /// Updates so far (training iterations).
    pub updates: u64,
}

/// What one update did (logged as `curriculum/<field>`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurriculumStats {
    /// Proficiency s (NaN when no step was recorded).
    pub s: f64,
    /// Gain α.
    pub alpha: f64,
    /// Tracking scale after the update.
    pub tracking_scale: f64,
    /// Interaction/contact scale after the update.
    pub interaction_scale: f64,
    /// Share of the episodes finished since the last update that ended in a fall (NaN when
    /// none finished).
    pub fall_share: f64,
    /// 1 if the iteration this update closes ran in the solo phase (no robot–robot
    /// collisions), else 0.
    pub solo: f64,
}

impl CurriculumStats {
    /// `(name, value)` pairs with stable metric names.
    pub fn metrics(&self) -> [(&'static str, f64); 6] {
        [
            ("curriculum/s", self.s),
            ("curriculum/alpha", self.alpha),
            ("curriculum/tracking_scale", self.tracking_scale),
            ("curriculum/interaction_scale", self.interaction_scale),
            ("curriculum/fall_share", self.fall_share),
            ("curriculum/solo", self.solo),
        ]
    }
}

impl CurriculumConfig {
    /// Checks ranges.
    pub fn validate(&self) -> Result<()> {
        let bad = |k: &str, m: &str| Err(EnvsError::config(format!("curriculum.{k}"), m));
        if !(self.proficiency.is_finite() && self.proficiency > 0.0 && self.proficiency <= 1.0) {
            return bad("proficiency", "must be in (0, 1]");
        }
        if !(self.min_tracking_scale > 0.0 && self.min_tracking_scale <= 1.0) {
            return bad("min_tracking_scale", "must be in (0, 1]");
        }
        if !(self.max_interaction_scale.is_finite() && self.max_interaction_scale >= 1.0) {
            return bad("max_interaction_scale", "must be finite and >= 1");
        }
        if let Some(m) = self.max_fall_share
            && !(0.0..=1.0).contains(&m)
        {
            return bad("max_fall_share", "must be in [0, 1] (or null)");
        }
        Ok(())
    }
}

/// `α(s)`: 1 below 1, `1/√s` from 1 on.
pub fn gain(s: f64) -> f64 {
    if s < 1.0 { 1.0 } else { 1.0 / s.sqrt() }
}

impl Curriculum {
    /// Scales start at 1.
    pub fn new(config: CurriculumConfig) -> Self {
        Curriculum {
            config,
            tracking_scale: 1.0,
            interaction_scale: 1.0,
            updates: 0,
        }
    }

    /// Whether the robots are still in the solo phase (`solo_iterations`), where they do not
    /// collide with each other.
    pub fn solo(&self) -> bool {
        self.config
            .solo_iterations
            .is_some_and(|n| self.updates < n)
    }

    /// The scale of a reward group.
    pub fn scale(&self, group: RewardGroup) -> f64 {
        match group {
            RewardGroup::Tracking => self.tracking_scale,
            RewardGroup::Interaction | RewardGroup::Contact => self.interaction_scale,
            RewardGroup::Regularization => 1.0,
        }
    }

    /// One update from the mean velocity kernel `k̄_vel` (`None`: no data, nothing changes)
    /// and the fall share of the episodes finished since the last update (`None`: none
    /// finished).
    pub fn update(&mut self, mean_kernel: Option<f64>, fall_share: Option<f64>) -> CurriculumStats {
        let s = mean_kernel.map_or(f64::NAN, |k| k / self.config.proficiency);
        let falling = matches!(
            (self.config.max_fall_share, fall_share),
            (Some(max), Some(share)) if share > max
        );
        let alpha = if self.config.enabled && s.is_finite() && !falling {
            gain(s)
        } else {
            1.0
        };
        self.tracking_scale =
            (self.tracking_scale * alpha).clamp(self.config.min_tracking_scale, 1.0);
        self.interaction_scale =
            (self.interaction_scale / alpha).clamp(1.0, self.config.max_interaction_scale);
        let solo = self.solo();
        self.updates += 1;
        CurriculumStats {
            s,
            alpha,
            tracking_scale: self.tracking_scale,
            interaction_scale: self.interaction_scale,
            fall_share: fall_share.unwrap_or(f64::NAN),
            solo: if solo { 1.0 } else { 0.0 },
        }
    }
}
