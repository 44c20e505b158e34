//! The env configuration (`env:` in an experiment YAML). Every field has a documented default;
//! unknown keys are errors.
//!
//! Note on `rewards`: a given map *replaces* the default term table (it does not merge with
//! it), so overlays that delete a term with `null` (JSON Merge Patch) behave as expected when
//! the base file lists the terms.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use serde_json::json;

use interplay_sim::SimConfig;

use crate::bodies::BodySetsConfig;
use crate::curriculum::CurriculumConfig;
use crate::error::{EnvsError, Result};
use crate::obs::{ObsTermSpec, check_group};
use crate::rewards::{RewardTermSpec, build_terms};
use crate::sampling::ResetConfig;
use crate::terminations::TerminationConfig;

/// The only task so far.
pub const TASK_INTERACTION_TRACKING: &str = "interaction_tracking";

/// Which clips of the library an env plays.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ClipSelection {
    /// Every clip.
    All,
    /// One clip by name.
    Clip(String),
    /// Every clip of a category.
    Category(String),
    /// A list of clip names.
    Names(Vec<String>),
}

/// Default `env.observations.clip`: the bound of the Python envs' observation Boxes (legged_gym's
/// `clip_observations`). Raw terms stay far inside it in normal motion.
pub const DEFAULT_OBS_CLIP: f64 = 100.0;

/// Default `env.action.clip`: the bound of the Python envs' action Boxes. With H1's
/// `action_scale` 0.25 a PD target offset of ±2.5 rad, about every joint's full range.
pub const DEFAULT_ACTION_CLIP: f64 = 10.0;

/// Observation groups.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ObservationsConfig {
    /// The actor's (deployable) terms, with optional noise.
    pub policy: Vec<ObsTermSpec>,
    /// The critic's terms per agent (noise ignored).
    pub critic: Vec<ObsTermSpec>,
    /// Per-agent terms whose concatenation over both agents is the global state; `None` uses
    /// the critic terms.
    pub state: Option<Vec<ObsTermSpec>>,
    /// The Python envs (`interplay.VecEnv`, PettingZoo, TorchRL) clip every observation array
    /// to `±clip` and report it as their Box bounds; default [`DEFAULT_OBS_CLIP`]. The native
    /// learner does not read it (it clips normalized observations at `learner.ppo.obs_clip`). Not
    /// serialized at its default, so frozen task hashes do not move.
    #[serde(skip_serializing_if = "is_default_obs_clip")]
    pub clip: f64,
}

fn is_default_obs_clip(clip: &f64) -> bool {
    *clip == DEFAULT_OBS_CLIP
}

fn is_default_action_clip(clip: &f64) -> bool {
    *clip == DEFAULT_ACTION_CLIP
}

fn terms(names: &[&str]) -> Vec<ObsTermSpec> {
    names
        .iter()
        .map(|n| ObsTermSpec::Name((*n).to_owned()))
        .collect()
}

fn noisy(name: &str, noise: f64) -> ObsTermSpec {
    ObsTermSpec::WithNoise {
        term: name.to_owned(),
        noise,
    }
}

impl Default for ObservationsConfig {
    /// The paper's interactive observation o_i = (s_prop, m̂, s_other, ĉ_i, ĉ_−i, c_i) with
    /// BeyondMimic's minimal proprioception/targets and noise, plus HOVER body targets; the
    /// critic adds privileged terms.
    fn default() -> Self {
        let mut policy = vec![
            noisy("base_ang_vel", 0.2),
            noisy("projected_gravity", 0.05),
            noisy("joint_pos_rel", 0.01),
            noisy("joint_vel", 0.5),
            ObsTermSpec::Name("last_action".into()),
            ObsTermSpec::Name("ref_joint_pos".into()),
            ObsTermSpec::Name("ref_joint_vel".into()),
            noisy("ref_anchor_pos_b", 0.25),
            noisy("ref_anchor_ori_b", 0.05),
        ];
        policy.extend(terms(&[
            "ref_body_pos_h",
            "partner_summary",
            "ref_contact_self",
            "ref_contact_partner",
            "contact_state",
            "ref_phase",
        ]));
        let mut critic: Vec<ObsTermSpec> = policy
            .iter()
            .map(|s| match s {
                ObsTermSpec::WithNoise { term, .. } => ObsTermSpec::Name(term.clone()),
                other => other.clone(),
            })
            .collect();
        critic.extend(terms(&[
            "base_lin_vel",
            "body_pos_b",
            "body_ori_b",
            "contact_force_mag",
            "agent_id",
        ]));
        ObservationsConfig {
            policy,
            critic,
            state: None,
            clip: DEFAULT_OBS_CLIP,
        }
    }
}

/// Measured-contact settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContactConfig {
    /// Force (N) above which a link counts as in contact (observations, metrics); 1 N as in
    /// HOVER and BeyondMimic.
    pub threshold: f64,
}

impl Default for ContactConfig {
    fn default() -> Self {
        ContactConfig { threshold: 1.0 }
    }
}

/// What a zero action holds: the PD target is `offset + action_scale × action`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActionOffset {
    /// The robot config's default joint pose (HOVER, BeyondMimic; the paper's setting).
    #[default]
    Default,
    /// The reference joint pose of the frame the step is judged against (PHC's residual
    /// action): a zero action already tracks the reference joints, so the policy learns
    /// corrections for balance and contact instead of the whole pose.
    Reference,
}

/// How policy actions become PD targets.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ActionConfig {
    /// What a zero action holds (`default` or `reference`).
    pub offset: ActionOffset,
    /// The Python envs clip actions to `±clip` before they reach the Rust env and report it
    /// as their action Box; default [`DEFAULT_ACTION_CLIP`]. The native learner does not read
    /// it. Not serialized at its default.
    #[serde(skip_serializing_if = "is_default_action_clip")]
    pub clip: f64,
}

impl Default for ActionConfig {
    fn default() -> Self {
        ActionConfig {
            offset: ActionOffset::default(),
            clip: DEFAULT_ACTION_CLIP,
        }
    }
}

impl ActionConfig {
    /// True for the paper's setting (kept out of serialized definitions, so the frozen
    /// benchmark tasks written before this key existed keep their hashes).
    pub fn is_default(&self) -> bool {
        *self == ActionConfig::default()
    }
}

/// The full env configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EnvConfig {
    /// Task id; only `interaction_tracking`.
    pub task: String,
    /// Clip selection; default `all`.
    pub clips: ClipSelection,
    /// Episode time limit (s); 10 (BeyondMimic). Episodes also end (truncated) at the clip end.
    pub episode_s: f64,
    /// Action parameterisation.
    #[serde(skip_serializing_if = "ActionConfig::is_default")]
    pub action: ActionConfig,
    /// Observation groups.
    pub observations: ObservationsConfig,
    /// Reward terms by instance name (`null` disables).
    pub rewards: BTreeMap<String, Option<RewardTermSpec>>,
    /// Multiply every reward by the control period (IsaacLab); default false (HOVER).
    pub rewards_scale_by_dt: bool,
    /// Tracking/interaction curriculum.
    pub curriculum: CurriculumConfig,
    /// Terminations.
    pub terminations: TerminationConfig,
    /// Reference-state initialization.
    pub reset: ResetConfig,
    /// Measured contact.
    pub contact: ContactConfig,
    /// Body sets.
    pub bodies: BodySetsConfig,
    /// Physics.
    pub sim: SimConfig,
}

/// The default reward table: HOVER tracking terms with HOVER's scales (÷ 16, so the joint
/// velocity term, the curriculum's r_vel, has weight 1), the paper's interaction and contact
/// terms, and regularizers.
pub fn default_rewards() -> BTreeMap<String, Option<RewardTermSpec>> {
    let t = |f: &str, w: f64, p: serde_json::Value| Some(RewardTermSpec::new(f, w, p));
    BTreeMap::from([
        (
            "joint_pos".into(),
            t("track_joint_pos_exp", 2.0, json!({"sigma": 0.5})),
        ),
        (
            "joint_vel".into(),
            t("track_joint_vel_exp", 1.0, json!({"sigma": 1.0})),
        ),
        (
            "body_lin_vel".into(),
            t("track_body_lin_vel_exp", 0.5, json!({"sigma": 10.0})),
        ),
        (
            "body_ang_vel".into(),
            t("track_body_ang_vel_exp", 0.5, json!({"sigma": 10.0})),
        ),
        (
            "body_pos".into(),
            t("track_body_pos_extended_exp", 1.875, json!({})),
        ),
        (
            "vr_keypoints".into(),
            t("track_vr_keypoints_exp", 3.125, json!({"sigma": 0.03})),
        ),
        (
            "interaction".into(),
            t(
                "interaction_exp",
                2.0,
                json!({"sigma_iw": 0.1, "sigma_int": 2.0, "d_min": 0.03}),
            ),
        ),
        (
            "contact".into(),
            t(
                "contact_expected",
                0.5,
                json!({"f_min": 10.0, "f_max": 200.0, "kappa": 0.5, "r_max": 1.0}),
            ),
        ),
        (
            "contact_penalty".into(),
            t(
                "contact_unexpected",
                -0.5,
                json!({"tau": 15.0, "kappa": 0.5}),
            ),
        ),
        ("action_rate".into(), t("action_rate_l2", -0.1, json!({}))),
        ("torques".into(), t("joint_torques_l2", -1e-5, json!({}))),
        (
            "joint_limits".into(),
            t("joint_pos_limits", -10.0, json!({"soft_ratio": 0.9})),
        ),
        ("termination".into(), t("termination", -15.0, json!({}))),
    ])
}

impl Default for EnvConfig {
    fn default() -> Self {
        EnvConfig {
            task: TASK_INTERACTION_TRACKING.into(),
            clips: ClipSelection::All,
            episode_s: 10.0,
            action: ActionConfig::default(),
            observations: ObservationsConfig::default(),
            rewards: default_rewards(),
            rewards_scale_by_dt: false,
            curriculum: CurriculumConfig::default(),
            terminations: TerminationConfig::default(),
            reset: ResetConfig::default(),
            contact: ContactConfig::default(),
            bodies: BodySetsConfig::default(),
            sim: SimConfig::default(),
        }
    }
}

impl EnvConfig {
    /// Checks every section that can be checked without a robot (reward parameters included).
    pub fn validate(&self) -> Result<()> {
        if self.task != TASK_INTERACTION_TRACKING {
            return Err(EnvsError::config(
                "task",
                format!(
                    "unknown task `{}`; known: {TASK_INTERACTION_TRACKING}",
                    self.task
                ),
            ));
        }
        if !(self.episode_s.is_finite() && self.episode_s > 0.0) {
            return Err(EnvsError::config(
                "episode_s",
                format!("must be finite and > 0, got {}", self.episode_s),
            ));
        }
        for (key, clip) in [
            ("action.clip", self.action.clip),
            ("observations.clip", self.observations.clip),
        ] {
            if !(clip.is_finite() && clip > 0.0) {
                return Err(EnvsError::config(
                    key,
                    format!("must be finite and > 0, got {clip}"),
                ));
            }
        }
        if !(self.contact.threshold.is_finite() && self.contact.threshold >= 0.0) {
            return Err(EnvsError::config(
                "contact.threshold",
                "must be finite and >= 0",
            ));
        }
        build_terms(self.rewards.iter())?;
        let groups = &self.observations;
        check_group("observations.policy", &groups.policy)?;
        check_group("observations.critic", &groups.critic)?;
        if let Some(state) = &groups.state {
            check_group("observations.state", state)?;
        }
        self.curriculum.validate()?;
        self.terminations.validate()?;
        self.reset.validate()?;
        self.sim.validate()?;
        Ok(())
    }
}
