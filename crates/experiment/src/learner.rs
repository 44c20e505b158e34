//! Learners selected by name: `learner.name` in an experiment YAML picks one from a registry,
//! so any registered learner trains on any experiment or benchmark task through the same
//! `interplay train`, `interplay grid`, evaluation and resume.
//!
//! Built in: `ppo` (PPO / MAPPO, configured by the `algo:` section) and `constant_search`
//! ([`ConstantSearch`], a minimal example). A new Rust learner implements [`Learner`]
//! (training: [`Algorithm`]; acting: [`Learner::act_deterministic`]), saves itself as a
//! [`LearnerCheckpoint`] (so checkpoint lookup, resume and evaluation find and verify it), and
//! is made known with [`register_learner`] before the CLI runs: a binary of a few lines calling
//! `register_learner` and then `interplay_cli::run_from` is an `interplay` with one more
//! learner (see `docs/benchmark.md`).
//!
//! [`LearnerCheckpoint`]: interplay_algos::checkpoint::LearnerCheckpoint

use std::path::Path;
use std::sync::{LazyLock, RwLock};

use candle_core::Device;
use interplay_algos::error::AlgoError;
use interplay_algos::ppo::Ppo;
use interplay_algos::trainer::Algorithm;
use interplay_core::env::EnvSpec;
use serde_json::Value;

pub use crate::constant_search::{ConstantSearch, ConstantSearchParams};
use crate::{Experiment, run::RunnerError};

/// A learner the experiment runner can train, checkpoint, resume and evaluate (`Send`: grid
/// workers and the Python trainer move it between threads).
pub trait Learner: Algorithm + Send {
    /// Deterministic actions `[n_envs, n_agents, act_dim]` for policy observations
    /// `[n_envs, n_agents, policy_dim]` (evaluation; `n_envs` may differ from training).
    fn act_deterministic(&self, policy_obs: &[f32]) -> Result<Vec<f32>, AlgoError>;
    /// Env steps (transitions of all envs) consumed so far.
    fn env_steps(&self) -> u64;
}

impl Learner for Ppo {
    fn act_deterministic(&self, policy_obs: &[f32]) -> Result<Vec<f32>, AlgoError> {
        Ppo::act_deterministic(self, policy_obs)
    }
    fn env_steps(&self) -> u64 {
        Ppo::env_steps(self)
    }
}

/// What a learner is created from.
pub struct LearnerInit<'a> {
    /// The whole typed experiment (`algo:`, `env:` ... for learners that want them).
    pub experiment: &'a Experiment,
    /// The learner's settings section `learner.<name>` (an empty map when not set).
    pub params: &'a Value,
    /// The training envs' shapes.
    pub spec: &'a EnvSpec,
    /// The run's seed.
    pub seed: u64,
}

/// A learner loaded from a checkpoint, with the env schedule state saved beside it.
pub struct LoadedLearner {
    /// The learner, ready to continue training or to act.
    pub learner: Box<dyn Learner>,
    /// The env's schedule state at the checkpoint (empty if the file has none).
    pub env_schedule: Vec<f64>,
}

/// One registered learner.
#[derive(Clone, Copy)]
pub struct LearnerKind {
    /// The name `learner.name` selects.
    pub name: &'static str,
    /// One line for `interplay learners`.
    pub about: &'static str,
    /// Checks the settings section `learner.<name>` (for `config check` and grid dry runs);
    /// the message names the key within the section.
    pub check: fn(params: &Value) -> Result<(), String>,
    /// A fresh learner.
    pub create: fn(init: &LearnerInit<'_>) -> Result<Box<dyn Learner>, RunnerError>,
    /// A learner from one of its checkpoints, for envs shaped like `spec` (`n_envs` may differ
    /// from training when only acting).
    pub load: fn(path: &Path, spec: &EnvSpec) -> Result<LoadedLearner, RunnerError>,
}

impl std::fmt::Debug for LearnerKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LearnerKind")
            .field("name", &self.name)
            .finish()
    }
}

static REGISTRY: LazyLock<RwLock<Vec<LearnerKind>>> =
    LazyLock::new(|| RwLock::new(vec![ppo_kind(), crate::constant_search::kind()]));

/// Makes a learner selectable by `learner.name` (replacing one of the same name).
pub fn register_learner(kind: LearnerKind) {
    let mut reg = REGISTRY
        .write()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    reg.retain(|k| k.name != kind.name);
    reg.push(kind);
}

/// Every registered learner, built-in ones first.
pub fn learners() -> Vec<LearnerKind> {
    REGISTRY
        .read()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
        .clone()
}

/// The registered learner `name`, or an error listing the known ones.
pub fn learner_kind(name: &str) -> Result<LearnerKind, String> {
    let all = learners();
    all.iter().find(|k| k.name == name).copied().ok_or_else(|| {
        let names: Vec<&str> = all.iter().map(|k| k.name).collect();
        format!(
            "unknown learner `{name}` (registered: {})",
            names.join(", ")
        )
    })
}

/// Loads a checkpoint of any registered learner (the file says which) to act with.
pub fn load_for_eval(path: &Path, spec: &EnvSpec) -> Result<Box<dyn Learner>, RunnerError> {
    let name = interplay_algos::checkpoint::learner_of(path)?;
    let kind = learner_kind(&name).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok((kind.load)(path, spec)?.learner)
}

fn ppo_kind() -> LearnerKind {
    LearnerKind {
        name: "ppo",
        about: "PPO / MAPPO (IPPO with a local critic, MAPPO with a centralized one); settings under `algo:`",
        check: |params| match params {
            Value::Null => Ok(()),
            Value::Object(m) if m.is_empty() => Ok(()),
            _ => Err("ppo takes its settings from `algo:`, not from `learner.ppo`".into()),
        },
        create: |init| {
            let mut cfg = init.experiment.algo.clone();
            cfg.seed = init.seed;
            Ok(Box::new(Ppo::new(cfg, init.spec, &Device::Cpu)?))
        },
        load: |path, spec| {
            // The rollout state is not loaded: a resumed run restarts its episodes anyway
            // (see `interplay_algos::trainer`), and evaluation may use another env count.
            Ok(LoadedLearner {
                learner: Box::new(Ppo::load_for_eval(path, spec, &Device::Cpu)?),
                env_schedule: interplay_algos::checkpoint::env_schedule_of(path)?,
            })
        },
    }
}
