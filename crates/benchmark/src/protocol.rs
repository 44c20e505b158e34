//! The evaluation protocol: every test clip from its first frame, a fixed number of episodes per
//! clip, one env, deterministic (noise-free) observations and resets, a fixed seed. Any policy,
//! Rust or Python, stepped through a [`ProtocolRun`] gets the same metrics for the same actions.

use interplay_core::env::{EnvSpec, StepOutput, VecMultiAgentEnv};
use interplay_envs::obs::ObsTermSpec;
use interplay_envs::sampling::{ClipOrder, PhaseSampling};
use interplay_envs::{EnvConfig, EpisodeRecord, EvalReport, InteractionEnv};
use serde::Serialize;

use crate::error::{BenchmarkError, Result};
use crate::policy::Policy;

/// The frozen protocol settings of a task.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Protocol {
    /// Episodes per test clip (clips are played round robin).
    pub episodes_per_clip: usize,
    /// Seed of the env's generator at reset.
    pub seed: u64,
}

/// The env settings the protocol imposes on a task's env: episodes from frame 0, clips round
/// robin, no observation or reset noise (so a deterministic policy gives one answer).
pub fn protocol_env_config(cfg: &EnvConfig) -> EnvConfig {
    let mut cfg = cfg.clone();
    cfg.reset.sampling = PhaseSampling::Start;
    cfg.reset.clip_order = ClipOrder::RoundRobin;
    cfg.reset.joint_pos_noise = 0.0;
    for term in &mut cfg.observations.policy {
        if let ObsTermSpec::WithNoise { term: name, .. } = term {
            *term = ObsTermSpec::Name(name.clone());
        }
    }
    cfg
}

/// What the protocol measured for one policy on one task.
#[derive(Debug, Clone, Serialize)]
pub struct ProtocolResult {
    /// Task id.
    pub task: String,
    /// Hash of the task's frozen definition.
    pub definition_hash: String,
    /// Policy name.
    pub policy: String,
    /// Env steps taken.
    pub steps: usize,
    /// The paper's metrics, overall and per category.
    pub report: EvalReport,
}

/// A protocol evaluation in progress, stepped by the caller (the Python front end drives it
/// one step at a time; [`run_policy`] drives it with a Rust [`Policy`]).
pub struct ProtocolRun {
    task: String,
    definition_hash: String,
    env: InteractionEnv,
    out: StepOutput,
    records: Vec<EpisodeRecord>,
    want: usize,
    steps: usize,
    max_steps: usize,
}

impl ProtocolRun {
    /// Starts the protocol on `env` (one scene, built with [`protocol_env_config`]) whose
    /// clips are the task's test clips.
    pub fn new(
        task: &str,
        definition_hash: &str,
        mut env: InteractionEnv,
        protocol: Protocol,
        max_clip_steps: usize,
    ) -> Result<Self> {
        let env_err = |e: &dyn std::fmt::Display| BenchmarkError::Env {
            task: task.to_owned(),
            message: e.to_string(),
        };
        if env.spec().n_envs != 1 {
            return Err(env_err(&"the protocol runs one scene"));
        }
        let clips = env.clip_names().len();
        let want = clips * protocol.episodes_per_clip.max(1);
        let mut out = StepOutput::new(env.spec());
        env.set_recording(true);
        env.reset(protocol.seed, &mut out)
            .map_err(|e| env_err(&e))?;
        let _ = env.take_records();
        Ok(Self {
            task: task.to_owned(),
            definition_hash: definition_hash.to_owned(),
            env,
            out,
            records: Vec::new(),
            want,
            steps: 0,
            max_steps: want * (max_clip_steps + 1),
        })
    }

    /// Spaces and sizes (one env).
    pub fn spec(&self) -> &EnvSpec {
        self.env.spec()
    }

    /// The `(term, dim)` layout of agent `a`'s policy observation.
    pub fn policy_layout(&self, a: usize) -> Vec<(&'static str, usize)> {
        self.env.observation_layout(a).policy
    }

    /// The current policy observations `[1, n_agents, policy_dim]`.
    pub fn observations(&self) -> &[f32] {
        &self.out.policy_obs
    }

    /// The last step's output (rewards, flags, infos).
    pub fn output(&self) -> &StepOutput {
        &self.out
    }

    /// Whether every protocol episode has been recorded.
    pub fn done(&self) -> bool {
        self.records.len() >= self.want
    }

    /// Steps the env with `actions` (`[1, n_agents, act_dim]`); returns [`ProtocolRun::done`].
    pub fn step(&mut self, actions: &[f32]) -> Result<bool> {
        if self.done() {
            return Ok(true);
        }
        if self.steps >= self.max_steps {
            return Err(BenchmarkError::Env {
                task: self.task.clone(),
                message: format!(
                    "{} of {} episodes after {} steps: episodes do not end",
                    self.records.len(),
                    self.want,
                    self.steps
                ),
            });
        }
        self.env
            .step(actions, &mut self.out)
            .map_err(|e| BenchmarkError::Env {
                task: self.task.clone(),
                message: e.to_string(),
            })?;
        self.steps += 1;
        self.records.extend(self.env.take_records());
        Ok(self.done())
    }

    /// The metrics of the recorded episodes.
    pub fn finish(mut self, policy: &str) -> ProtocolResult {
        self.records.truncate(self.want);
        ProtocolResult {
            task: self.task,
            definition_hash: self.definition_hash,
            policy: policy.to_owned(),
            steps: self.steps,
            report: EvalReport::from_records(&self.records),
        }
    }
}

/// Runs the protocol to the end with a Rust policy.
pub fn run_policy(mut run: ProtocolRun, policy: &mut dyn Policy) -> Result<ProtocolResult> {
    while !run.done() {
        let spec = run.spec().clone();
        let actions = policy.act(&spec, run.observations())?;
        let want = spec.n_envs * spec.n_agents() * spec.act_dim();
        if actions.len() != want {
            return Err(BenchmarkError::Policy {
                policy: policy.name(),
                message: format!("returned {} actions, expected {want}", actions.len()),
            });
        }
        run.step(&actions)?;
    }
    Ok(run.finish(&policy.name()))
}
