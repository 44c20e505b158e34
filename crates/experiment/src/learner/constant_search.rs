//! The minimal example learner: what implementing [`Learner`] takes.
//!
//! [`ConstantSearch`] is a (1+1) evolution strategy over one constant action vector per agent
//! (a joint-offset posture): each iteration perturbs the best vector with Gaussian noise, rolls
//! the candidate out for `steps` env steps from a fresh reset and keeps it if its mean reward
//! per agent-step is higher. It is a baseline of "how much does a posture alone buy", not a
//! serious learner. Select it with `learner: {name: constant_search, constant_search: {sigma, steps}}`.
//! With agents of different action widths the padding of a narrower agent's vector stays 0.

use std::path::Path;

use interplay_algos::checkpoint::{AgentWidths, LearnerCheckpoint, Width};
use interplay_algos::error::AlgoError;
use interplay_algos::ppo::Metrics;
use interplay_algos::trainer::{Algorithm, restart_seed};
use interplay_core::config::{ParamError, parse_params};
use interplay_core::env::{EnvSpec, StepOutput, VecMultiAgentEnv};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::contract::{Learner, LearnerKind, LoadedLearner};
use crate::run::RunnerError;

/// Settings of `constant_search` (`learner.constant_search`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ConstantSearchParams {
    /// Perturbation standard deviation (action units). Default 0.1.
    pub sigma: f32,
    /// Env steps per evaluation of a candidate. Default 100.
    pub steps: usize,
}

impl Default for ConstantSearchParams {
    fn default() -> Self {
        Self {
            sigma: 0.1,
            steps: 100,
        }
    }
}

impl ConstantSearchParams {
    /// Typed settings from the section (null or `{}`: the defaults); errors name the key.
    pub fn from_value(params: &Value) -> Result<Self, ParamError> {
        let p: Self = match params {
            Value::Null => Self::default(),
            v @ Value::Object(_) => parse_params(v)?,
            other => {
                return Err(ParamError::whole(format!(
                    "expected a map of settings, got {other}"
                )));
            }
        };
        if !(p.sigma.is_finite() && p.sigma > 0.0) {
            return Err(ParamError::at(
                "sigma",
                format!("must be > 0, got {}", p.sigma),
            ));
        }
        if p.steps == 0 {
            return Err(ParamError::at("steps", "must be at least 1"));
        }
        Ok(p)
    }
}

/// The example learner's state.
#[derive(Debug, Clone, PartialEq)]
pub struct ConstantSearch {
    /// Seed of the perturbations and episode restarts.
    pub seed: u64,
    /// Its settings.
    pub params: ConstantSearchParams,
    /// Agents of the env it acts in.
    pub n_agents: usize,
    /// Policy observation size per agent (to count the envs of an observation batch).
    pub policy_dim: usize,
    /// The best action vector `[n_agents, act_dim]` (0 in the padding of narrower agents).
    pub best: Vec<f32>,
    /// The agents' widths (saved, so a checkpoint is checked against the env it loads into).
    pub agent_widths: Vec<AgentWidths>,
    /// Its mean reward per agent-step (−∞ before the first evaluation).
    pub best_score: f64,
    /// Completed iterations.
    pub iteration: u64,
    /// Env steps consumed (all envs).
    pub env_steps: u64,
}

/// The learner's registry entry.
pub(crate) fn kind() -> LearnerKind {
    LearnerKind {
        name: "constant_search",
        about: "example: (1+1) evolution strategy over one constant posture per agent",
        check: |params| ConstantSearchParams::from_value(params).map(|_| ()),
        create: |init| {
            let params = ConstantSearchParams::from_value(init.params).map_err(|e| {
                RunnerError::Failed(format!(
                    "{}: {}",
                    e.key_path("learner.constant_search"),
                    e.message
                ))
            })?;
            Ok(Box::new(ConstantSearch::new(init.spec, init.seed, params)))
        },
        load: |path, spec| {
            let (learner, env_schedule) = ConstantSearch::load(path, spec)?;
            Ok(LoadedLearner {
                learner: Box::new(learner),
                env_schedule,
            })
        },
    }
}

impl ConstantSearch {
    /// Starts from zero actions (the default pose).
    pub fn new(spec: &EnvSpec, seed: u64, params: ConstantSearchParams) -> Self {
        Self {
            seed,
            params,
            n_agents: spec.n_agents(),
            policy_dim: spec.policy_dim(),
            best: vec![0.0; spec.n_agents() * spec.act_dim()],
            agent_widths: AgentWidths::of(spec),
            best_score: f64::NEG_INFINITY,
            iteration: 0,
            env_steps: 0,
        }
    }

    /// Reads a checkpoint written by [`Algorithm::save_checkpoint`], for envs shaped like
    /// `spec`; returns the env schedule state saved with it.
    pub fn load(path: &Path, spec: &EnvSpec) -> Result<(Self, Vec<f64>), AlgoError> {
        let ck = LearnerCheckpoint::load(path)?;
        let bad = |msg: String| AlgoError::Checkpoint {
            path: path.to_owned(),
            msg,
        };
        let num = |key: &str| -> Result<u64, AlgoError> {
            ck.meta_str(path, key)?
                .parse()
                .map_err(|_| bad(format!("metadata `{key}` is not a number")))
        };
        let params = ConstantSearchParams {
            sigma: f32::from_bits(num("sigma_bits")? as u32),
            steps: num("steps")? as usize,
        };
        ck.check_agent_widths(path, spec, &[Width::Action])?;
        let best = ck
            .tensor(path, "best", spec.n_agents() * spec.act_dim())?
            .to_vec();
        let learner = Self {
            seed: num("seed")?,
            params,
            n_agents: spec.n_agents(),
            policy_dim: spec.policy_dim(),
            best,
            agent_widths: AgentWidths::of(spec),
            best_score: f64::from_bits(num("best_score_bits")?),
            iteration: ck.iteration,
            env_steps: num("env_steps")?,
        };
        Ok((learner, ck.env_schedule))
    }

    /// Mean reward per agent-step of `candidate` over `params.steps` steps from a fresh reset.
    fn score(
        &mut self,
        candidate: &[f32],
        env: &mut dyn VecMultiAgentEnv,
    ) -> Result<f64, AlgoError> {
        let spec = env.spec().clone();
        let mut out = StepOutput::new(&spec);
        env.reset(restart_seed(self.seed, self.iteration), &mut out)?;
        let actions = candidate.repeat(spec.n_envs);
        let mut total = 0.0;
        for _ in 0..self.params.steps {
            env.step(&actions, &mut out)?;
            total += out.rewards.iter().map(|r| f64::from(*r)).sum::<f64>();
        }
        self.env_steps += (self.params.steps * spec.n_envs) as u64;
        Ok(total / (self.params.steps * spec.n_envs * spec.n_agents()).max(1) as f64)
    }
}

impl Algorithm for ConstantSearch {
    fn train_iteration(&mut self, env: &mut dyn VecMultiAgentEnv) -> Result<Metrics, AlgoError> {
        let mut rng = ChaCha8Rng::seed_from_u64(restart_seed(self.seed ^ 0x5eed, self.iteration));
        let mut candidate: Vec<f32> = if self.best_score.is_finite() {
            let sigma = self.params.sigma;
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
        // Every value is drawn (the same draws as for agents alike); the padding is no action.
        env.spec().zero_action_padding(&mut candidate);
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

    fn save_checkpoint(&self, path: &Path, env_schedule: &[f64]) -> Result<(), AlgoError> {
        let meta = [
            ("seed", self.seed.to_string()),
            ("sigma_bits", self.params.sigma.to_bits().to_string()),
            ("steps", self.params.steps.to_string()),
            ("best_score_bits", self.best_score.to_bits().to_string()),
            ("env_steps", self.env_steps.to_string()),
        ];
        let mut ck = LearnerCheckpoint {
            learner: "constant_search".into(),
            iteration: self.iteration,
            env_schedule: env_schedule.to_vec(),
            tensors: [("best".to_owned(), self.best.clone())].into(),
            meta: meta.into_iter().map(|(k, v)| (k.to_owned(), v)).collect(),
            ..LearnerCheckpoint::default()
        };
        ck.set_agent_widths(&self.agent_widths);
        ck.save(path)
    }

    fn restart_episodes(&mut self, _env: &mut dyn VecMultiAgentEnv) -> Result<(), AlgoError> {
        Ok(()) // every candidate evaluation starts from its own reset
    }
}

impl Learner for ConstantSearch {
    fn act_deterministic(&self, policy_obs: &[f32]) -> Result<Vec<f32>, AlgoError> {
        // A posture: the observations only tell how many envs act.
        let n_envs = policy_obs.len() / (self.n_agents * self.policy_dim).max(1);
        Ok(self.best.repeat(n_envs))
    }
    fn env_steps(&self) -> u64 {
        self.env_steps
    }
}

#[cfg(test)]
mod tests {
    use interplay_algos::testenvs::{hetero::VecHeteroRendezvous, rendezvous::VecRendezvous};

    use super::*;

    #[test]
    fn narrower_agents_keep_zero_padding_and_checkpoints_name_other_agents() {
        let mut env = VecHeteroRendezvous::new(2);
        let params = ConstantSearchParams {
            sigma: 0.5,
            steps: 5,
        };
        let mut learner = ConstantSearch::new(env.spec(), 3, params);
        let mut improved = 0;
        for _ in 0..6 {
            let before = learner.best_score;
            learner.train_iteration(&mut env).expect("iteration");
            improved += usize::from(learner.best_score > before);
        }
        assert!(improved >= 2, "{improved}");
        // Agent 0 acts in 2 of the 3 values of its row, agent 1 in all 3.
        let b = &learner.best;
        assert_eq!(b.len(), 6);
        assert!(
            b[2] == 0.0 && b[..2].iter().chain(&b[3..]).all(|v| *v != 0.0),
            "{b:?}"
        );
        let acts = learner.act_deterministic(&[0.0; 2 * 2 * 6]).expect("act");
        assert_eq!(acts, b.repeat(2));

        let dir = tempfile::tempdir().expect("tmp");
        let path = dir.path().join("cs.safetensors");
        learner.save_checkpoint(&path, &[]).expect("save");
        let (back, _) = ConstantSearch::load(&path, env.spec()).expect("load");
        assert_eq!(back, learner);
        let e =
            ConstantSearch::load(&path, VecRendezvous::new(2).spec()).expect_err("other agents");
        assert!(
            e.to_string()
                .contains("agent 1 (humanoid_1) has action 2 in this env, the checkpoint was saved for action 3"),
            "{e}"
        );
    }
}
