//! What a learner is to the experiment runner: the [`Learner`] trait, what one is created
//! from, and the registry entry ([`LearnerKind`]) that makes it selectable by name.

use std::path::Path;

use interplay_algos::error::AlgoError;
use interplay_algos::trainer::Algorithm;
use interplay_core::config::ParamError;
use interplay_core::env::EnvSpec;
use serde_json::Value;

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

/// What a learner is created from.
pub struct LearnerInit<'a> {
    /// The whole typed experiment (`env:`, `learner.ppo` ... for learners that want them).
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
    /// the error names the key within the section.
    pub check: fn(params: &Value) -> Result<(), ParamError>,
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
