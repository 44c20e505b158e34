//! Policies the protocol evaluates: anything that maps policy observations to actions.

use std::path::Path;

use interplay_core::env::EnvSpec;
use interplay_experiment::learner::{Learner, load_for_eval};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::{BenchmarkError, Result};

/// A policy under evaluation. Observations are `[n_envs, n_agents, policy_dim]` and actions
/// `[n_envs, n_agents, act_dim]`, both contiguous in the env's layout ([`EnvSpec`]).
pub trait Policy {
    /// A short name for reports and leaderboard rows.
    fn name(&self) -> String;
    /// Actions for the observations of every env and agent.
    fn act(&mut self, spec: &EnvSpec, policy_obs: &[f32]) -> Result<Vec<f32>>;
}

/// Zero actions: every joint holds its default pose (actions are offsets from it).
#[derive(Debug, Default, Clone, Copy)]
pub struct ZeroPolicy;

impl Policy for ZeroPolicy {
    fn name(&self) -> String {
        "zero".into()
    }
    fn act(&mut self, spec: &EnvSpec, _obs: &[f32]) -> Result<Vec<f32>> {
        Ok(vec![0.0; spec.n_envs * spec.n_agents() * spec.act_dim()])
    }
}

/// Uniform random actions in `[-1, 1]` from a seeded generator (reproducible per seed).
#[derive(Debug, Clone)]
pub struct RandomPolicy {
    rng: ChaCha8Rng,
}

impl RandomPolicy {
    /// A random policy whose action sequence is fixed by `seed`.
    pub fn new(seed: u64) -> Self {
        Self {
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }
}

impl Policy for RandomPolicy {
    fn name(&self) -> String {
        "random".into()
    }
    fn act(&mut self, spec: &EnvSpec, _obs: &[f32]) -> Result<Vec<f32>> {
        let n = spec.n_envs * spec.n_agents() * spec.act_dim();
        Ok((0..n).map(|_| self.rng.random_range(-1.0..=1.0)).collect())
    }
}

/// A trained policy: a checkpoint of any registered learner (PPO/MAPPO, the example
/// `constant_search`, or one a program registered), acting deterministically.
pub struct TrainedPolicy {
    learner: Box<dyn Learner>,
    name: String,
}

impl TrainedPolicy {
    /// Loads a checkpoint written by `interplay train` for envs shaped like `spec`; the file
    /// says which learner reads it.
    pub fn load(path: &Path, spec: &EnvSpec, name: impl Into<String>) -> Result<Self> {
        let learner = load_for_eval(path, spec).map_err(|e| BenchmarkError::Policy {
            policy: path.display().to_string(),
            message: e.to_string(),
        })?;
        Ok(Self {
            learner,
            name: name.into(),
        })
    }
}

impl Policy for TrainedPolicy {
    fn name(&self) -> String {
        self.name.clone()
    }
    fn act(&mut self, _spec: &EnvSpec, policy_obs: &[f32]) -> Result<Vec<f32>> {
        self.learner
            .act_deterministic(policy_obs)
            .map_err(|e| BenchmarkError::Policy {
                policy: self.name.clone(),
                message: e.to_string(),
            })
    }
}
