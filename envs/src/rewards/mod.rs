//! Reward modules: a trait, a registry of functions (the built-in ones, and those another crate
//! adds with [`register_reward_function`]), typed parameters and the YAML term specification.
//!
//! A reward term is a named instance in `env.rewards`:
//! ```yaml
//! rewards:
//!   joint_vel: { fn: track_joint_vel_exp, weight: 16.0, group: tracking, sigma: 1.0 }
//!   interaction: { fn: interaction_exp, weight: 10.0, sigma_iw: 0.1, sigma_int: 2.0 }
//!   action_rate: { fn: action_rate_l2, weight: -0.1 }
//! ```
//! `fn` names a registered function (default: the instance name), `weight` multiplies the
//! value, `group` (`tracking | interaction | contact | regularization`, default per function)
//! selects the curriculum scale, and every other key is a typed parameter of the function
//! (unknown keys are errors). `null` or `weight: 0` disables a term. The reward of agent i is
//! `Σ_terms weight · scale(group) · value_i` (× dt when `rewards_scale_by_dt`). The contact
//! terms are team terms: one value per env, given to every agent. The interaction reward is
//! per agent: agent i's value covers its keypoint pairs with every other agent (for two
//! agents both get the same, the paper's team value).
//! The catalogue with formulas and defaults is `docs/rewards.md`.

mod contact;
mod interaction;
mod regularizers;
mod tracking;

use std::sync::{LazyLock, PoisonError, RwLock};

use serde::de::DeserializeOwned;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use serde_json::{Map, Value};

/// Why a term's parameters were refused (the parameter and what is wrong); re-exported so a
/// crate that registers a term needs nothing else.
pub use interplay_core::config::ParamError;

pub use contact::{
    ContactExpected, ContactUnexpected, expected_contact_reward, unexpected_contact_penalty,
};
pub use interaction::{Interaction, interaction_reward, interaction_rewards};
pub use regularizers::{
    ActionRate, ForceSource, JointLimitsPenalty, JointSubset, Termination, TorquesL2,
    UndesiredContacts,
};
pub use tracking::{BodyPosExtended, Kernel, Quantity, RelativeReference, TrackingTerm};

use crate::context::StepContext;
use crate::error::{EnvsError, Result};

/// The curriculum group of a term.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RewardGroup {
    /// Motion tracking (scaled by α).
    Tracking,
    /// The interaction reward (scaled by 1/α).
    Interaction,
    /// Contact reward / penalty (scaled by 1/α).
    Contact,
    /// Regularizers and penalties (never scaled).
    Regularization,
}

/// A reward function: a pure computation over a step context.
pub trait RewardTerm: Send + Sync + std::fmt::Debug {
    /// Writes the unweighted value of every agent: `out[i]` for `ctx.agents[i]` (the env
    /// passes `out.len() == ctx.agents.len()`; team terms write the same value to each).
    fn compute(&self, ctx: &StepContext<'_>, out: &mut [f64]);
    /// Whether the term reads the simulated state (false: it can be evaluated on a step whose
    /// physics failed, e.g. the termination penalty).
    fn needs_state(&self) -> bool {
        true
    }
}

/// Builds a term from the parameters of its YAML entry (every key but `fn`, `weight` and
/// `group`); the message of an error names the parameter.
pub type RewardBuilder =
    fn(params: &Map<String, Value>) -> std::result::Result<Box<dyn RewardTerm>, ParamError>;

/// One registered reward function.
#[derive(Clone, Copy, Debug)]
pub struct RegistryEntry {
    /// Function name (`fn:` in YAML).
    pub name: &'static str,
    /// Group used when the YAML gives none.
    pub default_group: RewardGroup,
    /// Builds the term from its parameter map.
    pub build: RewardBuilder,
}

/// A term's parameters parsed into its typed struct (use `#[serde(deny_unknown_fields)]` so a
/// misspelt key is an error); the error names the parameter at fault.
pub fn parse_params<P: DeserializeOwned>(
    params: &Map<String, Value>,
) -> std::result::Result<P, ParamError> {
    interplay_core::config::parse_params(&Value::Object(params.clone()))
}

macro_rules! entry {
    ($name:literal, $group:ident, $ty:ty) => {
        RegistryEntry {
            name: $name,
            default_group: RewardGroup::$group,
            build: |p| Ok(Box::new(parse_params::<$ty>(p)?.validated()?) as Box<dyn RewardTerm>),
        }
    };
    ($name:literal, $group:ident, tracking $q:ident, $kernel:ident) => {
        RegistryEntry {
            name: $name,
            default_group: RewardGroup::$group,
            build: |p| {
                Ok(
                    Box::new(TrackingTerm::build(Quantity::$q, Kernel::$kernel, p)?)
                        as Box<dyn RewardTerm>,
                )
            },
        }
    };
}

/// The built-in reward functions, sorted by name.
pub static BUILTIN_FUNCTIONS: &[RegistryEntry] = &[
    entry!("action_rate_l2", Regularization, ActionRate),
    entry!("contact_expected", Contact, ContactExpected),
    entry!("contact_unexpected", Contact, ContactUnexpected),
    entry!("interaction_exp", Interaction, Interaction),
    entry!("joint_pos_limits", Regularization, JointLimitsPenalty),
    entry!("joint_torques_l2", Regularization, TorquesL2),
    entry!("motion_body_ang_vel_exp", Tracking, tracking BmBodyAngVel, Std),
    entry!("motion_body_lin_vel_exp", Tracking, tracking BmBodyLinVel, Std),
    entry!("motion_body_ori_exp", Tracking, tracking BmBodyOri, Std),
    entry!("motion_body_pos_exp", Tracking, tracking BmBodyPos, Std),
    entry!("motion_global_anchor_ori_exp", Tracking, tracking BmAnchorOri, Std),
    entry!("motion_global_anchor_pos_exp", Tracking, tracking BmAnchorPos, Std),
    entry!("termination", Regularization, Termination),
    entry!("track_body_ang_vel_exp", Tracking, tracking HoverBodyAngVel, Sigma),
    entry!("track_body_lin_vel_exp", Tracking, tracking HoverBodyLinVel, Sigma),
    entry!("track_body_pos_extended_exp", Tracking, BodyPosExtended),
    entry!("track_joint_pos_exp", Tracking, tracking HoverJointPos, Sigma),
    entry!("track_joint_vel_exp", Tracking, tracking HoverJointVel, Sigma),
    entry!("track_vr_keypoints_exp", Tracking, tracking HoverVrKeypoints, Sigma),
    entry!("undesired_contacts", Regularization, UndesiredContacts),
];

static REGISTRY: LazyLock<RwLock<Vec<RegistryEntry>>> =
    LazyLock::new(|| RwLock::new(BUILTIN_FUNCTIONS.to_vec()));

/// Makes a reward function selectable by `fn:` (replacing one of the same name, built-in
/// ones included). Call it before the env is built; see `docs/extending.md`.
pub fn register_reward_function(entry: RegistryEntry) {
    let mut reg = REGISTRY.write().unwrap_or_else(PoisonError::into_inner);
    reg.retain(|e| e.name != entry.name);
    let at = reg.partition_point(|e| e.name < entry.name);
    reg.insert(at, entry);
}

/// Every registered reward function, sorted by name.
pub fn reward_functions() -> Vec<RegistryEntry> {
    REGISTRY
        .read()
        .unwrap_or_else(PoisonError::into_inner)
        .clone()
}

/// Looks up a registered function.
pub fn lookup(name: &str) -> Option<RegistryEntry> {
    let reg = REGISTRY.read().unwrap_or_else(PoisonError::into_inner);
    reg.binary_search_by(|e| e.name.cmp(name))
        .ok()
        .map(|i| reg[i])
}

/// Names of every registered function.
pub fn function_names() -> Vec<&'static str> {
    reward_functions().iter().map(|e| e.name).collect()
}

/// A reward term as written in YAML (the function's parameters kept as a map until built).
#[derive(Clone, Debug, PartialEq)]
pub struct RewardTermSpec {
    /// Registered function (`fn:`); `None` uses the instance name.
    pub function: Option<String>,
    /// Weight (0 disables).
    pub weight: f64,
    /// Curriculum group; `None` uses the function's default.
    pub group: Option<RewardGroup>,
    /// The function's own parameters.
    pub params: Map<String, Value>,
}

impl RewardTermSpec {
    /// A spec for `function` with `weight` and parameters given as JSON.
    pub fn new(function: &str, weight: f64, params: Value) -> Self {
        RewardTermSpec {
            function: Some(function.to_owned()),
            weight,
            group: None,
            params: match params {
                Value::Object(m) => m,
                _ => Map::new(),
            },
        }
    }
}

impl<'de> Deserialize<'de> for RewardTermSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        use serde::de::Error;
        let mut map = Map::<String, Value>::deserialize(d)?;
        let function = match map.remove("fn") {
            None | Some(Value::Null) => None,
            Some(Value::String(s)) => Some(s),
            Some(other) => {
                return Err(D::Error::custom(format!(
                    "fn: expected a function name, got {other}"
                )));
            }
        };
        let weight = match map.remove("weight") {
            Some(v) => v
                .as_f64()
                .ok_or_else(|| D::Error::custom(format!("weight: expected a number, got {v}")))?,
            None => return Err(D::Error::custom("missing field `weight`")),
        };
        let group = match map.remove("group") {
            None | Some(Value::Null) => None,
            Some(v) => Some(
                serde_json::from_value(v).map_err(|e| D::Error::custom(format!("group: {e}")))?,
            ),
        };
        Ok(RewardTermSpec {
            function,
            weight,
            group,
            params: map,
        })
    }
}

impl Serialize for RewardTermSpec {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        let mut map = self.params.clone();
        if let Some(f) = &self.function {
            map.insert("fn".into(), Value::String(f.clone()));
        }
        map.insert("weight".into(), Value::from(self.weight));
        if let Some(g) = self.group {
            map.insert(
                "group".into(),
                serde_json::to_value(g).map_err(serde::ser::Error::custom)?,
            );
        }
        map.serialize(s)
    }
}

/// An active, built reward term.
#[derive(Debug)]
pub struct ActiveTerm {
    /// Instance name (the YAML key; logged as `episode_reward/<name>`).
    pub name: String,
    /// Function name.
    pub function: &'static str,
    /// Weight.
    pub weight: f64,
    /// Curriculum group.
    pub group: RewardGroup,
    /// The term.
    pub term: Box<dyn RewardTerm>,
}

/// Builds the active terms (sorted by instance name; `None` and zero weights skipped).
pub fn build_terms<'a>(
    specs: impl IntoIterator<Item = (&'a String, &'a Option<RewardTermSpec>)>,
) -> Result<Vec<ActiveTerm>> {
    let mut out = Vec::new();
    for (name, spec) in specs {
        let Some(spec) = spec else { continue };
        let key = format!("rewards.{name}");
        if !spec.weight.is_finite() {
            return Err(EnvsError::config(format!("{key}.weight"), "must be finite"));
        }
        let fname = spec.function.as_deref().unwrap_or(name);
        let entry = lookup(fname).ok_or_else(|| {
            EnvsError::config(
                format!("{key}.fn"),
                format!(
                    "unknown reward function `{fname}`; known: {}",
                    function_names().join(", ")
                ),
            )
        })?;
        let term = (entry.build)(&spec.params)
            .map_err(|e| EnvsError::config(e.key_path(&key), e.message))?;
        if spec.weight == 0.0 {
            continue;
        }
        out.push(ActiveTerm {
            name: name.clone(),
            function: entry.name,
            weight: spec.weight,
            group: spec.group.unwrap_or(entry.default_group),
            term,
        });
    }
    out.sort_by(|a, b| a.name.cmp(&b.name));
    Ok(out)
}

/// Checks that a parameter is finite and > 0.
pub(crate) fn positive(key: &str, v: f64) -> std::result::Result<(), ParamError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ParamError::at(
            key,
            format!("must be finite and > 0, got {v}"),
        ))
    }
}

/// Squared norm mean over a set of index pairs.
pub(crate) fn mean<I: Iterator<Item = f64>>(it: I) -> f64 {
    let (s, n) = it.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    if n == 0 { 0.0 } else { s / n as f64 }
}

/// The mean of an iterator (0 when empty).
pub fn mean_of<I: Iterator<Item = f64>>(it: I) -> f64 {
    mean(it)
}
