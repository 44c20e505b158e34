//! A minimal example of a new learner on the benchmark: what implementing
//! [`interplay_algos::trainer::Algorithm`] and [`Policy`] takes.
//!
//! [`ConstantSearch`] is a (1+1) evolution strategy over one constant action vector per agent
//! (a joint-offset posture): each iteration perturbs the best vector with Gaussian noise, rolls
//! the candidate out for `steps` env steps and keeps it if its mean reward per agent-step is
//! higher. It is a baseline of "how much does a posture alone buy", not a serious learner.

use std::path::Path;

use interplay_algos::error::AlgoError;
use interplay_algos::ppo::Metrics;
use interplay_algos::trainer::{Algorithm, restart_seed};
use interplay_core::env::{EnvSpec, StepOutput, VecMultiAgentEnv};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::policy::Policy;

/// The example learner's state (also its checkpoint, as JSON).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConstantSearch {
    /// Seed of the perturbations and episode restarts.
    pub seed: u64,
    /// Perturbation standard deviation.
    pub sigma: f32,
    /// Env steps per evaluation of a candidate.
    pub steps: usize,
    /// The best action vector `[n_agents, act_dim]`.
    pub best: Vec<f32>,
    /// Its mean reward per agent-step (−∞ before the first evaluation).
    pub best_score: f64,
    /// Completed iterations.
    pub iteration: u64,
}

impl ConstantSearch {
    /// Starts from zero actions (the default pose).
    pub fn new(spec: &EnvSpec, seed: u64, sigma: f32, steps: usize) -> Self {
        Self {
            seed,
            sigma,
            steps,
            best: vec![0.0; spec.n_agents() * spec.act_dim()],
            best_score: f64::NEG_INFINITY,
            iteration: 0,
        }
    }

    /// Mean reward per agent-step of `candidate` over `self.steps` steps from a fresh reset.
    fn score(&self, candidate: &[f32], env: &mut dyn VecMultiAgentEnv) -> Result<f64, AlgoError> {
        let spec = env.spec().clone();
        let mut out = StepOutput::new(&spec);
        env.reset(restart_seed(self.seed, self.iteration), &mut out)?;
        let actions = candidate.repeat(spec.n_envs);
        let mut total = 0.0;
        for _ in 0..self.steps {
            env.step(&actions, &mut out)?;
            total += out.rewards.iter().map(|r| f64::from(*r)).sum::<f64>();
        }
        Ok(total / (self.steps * spec.n_envs * spec.n_agents()).max(1) as f64)
    }
}

impl Algorithm for ConstantSearch {
    fn train_iteration(&mut self, env: &mut dyn VecMultiAgentEnv) -> Result<Metrics, AlgoError> {
        let mut rng = ChaCha8Rng::seed_from_u64(restart_seed(self.seed ^ 0x5eed, self.iteration));
        let candidate: Vec<f32> = if self.best_score.is_finite() {
            let sigma = self.sigma;
            self.best
                .iter()
                .map(|b| {
                    let z: f32 = StandardNormal.sample(&mut rng);
                    b + sigma * z
                })
                .collect()
        } else {
            self.best.clone()
        };
        let score = self.score(&candidate, env)?;
        if score > self.best_score {
            self.best = candidate;
            self.best_score = score;
        }
        self.iteration += 1;
        Ok(Metrics::from([
            ("search/candidate_score".to_owned(), score),
            ("search/best_score".to_owned(), self.best_score),
        ]))
    }

    fn iteration(&self) -> u64 {
        self.iteration
    }

    fn save_checkpoint(&self, path: &Path, _env_schedule: &[f64]) -> Result<(), AlgoError> {
        let io = |source| AlgoError::Io {
            path: path.to_owned(),
            source,
        };
        let text = serde_json::to_string(self).map_err(|e| io(std::io::Error::other(e)))?;
        interplay_core::io::write_atomic(path, text).map_err(io)
    }

    fn restart_episodes(&mut self, _env: &mut dyn VecMultiAgentEnv) -> Result<(), AlgoError> {
        Ok(()) // every candidate evaluation starts from its own reset
    }
}

impl Policy for ConstantSearch {
    fn name(&self) -> String {
        "constant-search".into()
    }
    fn act(&mut self, spec: &EnvSpec, _obs: &[f32]) -> Result<Vec<f32>> {
        Ok(self.best.repeat(spec.n_envs))
    }
}
