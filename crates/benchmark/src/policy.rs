//! Policies the protocol evaluates: anything that maps policy observations to actions.

use std::path::Path;

use interplay_core::env::{AgentSpaces, EnvSpec};
use interplay_core::spaces::BoxSpace;
use interplay_envs::env::observation_layouts_of;
use interplay_envs::obs::ObsLayout;
use interplay_experiment::learner::{Learner, load_for_eval};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::{BenchmarkError, Result};
use crate::protocol::ProtocolRun;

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

/// Uniform random actions in `[-1, 1]` from a seeded generator (reproducible per seed); 0 in
/// the padding of narrower agents.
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
        let mut actions: Vec<f32> = (0..n).map(|_| self.rng.random_range(-1.0..=1.0)).collect();
        // The same draws as for agents alike; a narrower agent's padding is no action.
        spec.zero_action_padding(&mut actions);
        Ok(actions)
    }
}

/// A trained policy: a checkpoint of any registered learner (PPO/MAPPO, the example
/// `constant_search`, or one a program registered), acting deterministically.
pub struct TrainedPolicy {
    learner: Box<dyn Learner>,
    name: String,
    /// For a policy that reads only some of the env's policy terms: per agent, the columns
    /// of its observation row it reads, in its own order.
    columns: Option<Vec<Vec<usize>>>,
}

impl TrainedPolicy {
    /// Loads a checkpoint written by `interplay train` for envs shaped like `spec`; the file
    /// says which learner reads it.
    pub fn load(path: &Path, spec: &EnvSpec, name: impl Into<String>) -> Result<Self> {
        Ok(Self {
            learner: load_checkpoint(path, spec)?,
            name: name.into(),
            columns: None,
        })
    }

    /// The policy of checkpoint `path` for the protocol `run`. When the checkpoint's run
    /// directory says the policy was trained on a subset of the task's policy terms (the
    /// paper's proprioception-only baselines read no partner or contact terms), it is given
    /// those columns of the task's observation, in its own order: the task, its env and its
    /// metrics stay as they are, and the policy ignores what it never learned to read. Its
    /// name then says how many terms it reads.
    pub fn for_protocol(path: &Path, run: &ProtocolRun, name: &str) -> Result<Self> {
        let spec = run.spec();
        let task_terms: Vec<_> = (0..spec.n_agents()).map(|a| run.policy_layout(a)).collect();
        let Some(own) = own_layout(path, spec.n_agents()) else {
            return Self::load(path, spec, name);
        };
        if own.iter().zip(&task_terms).all(|(o, t)| &o.policy == t) {
            return Self::load(path, spec, name);
        }
        let columns = own
            .iter()
            .zip(&task_terms)
            .map(|(own, task)| {
                subset_columns(task, &own.policy).ok_or_else(|| {
                    let missing: Vec<&str> = own
                        .policy
                        .iter()
                        .filter(|t| !task.contains(t))
                        .map(|(n, _)| *n)
                        .collect();
                    BenchmarkError::Policy {
                        policy: path.display().to_string(),
                        message: format!(
                            "reads observation terms the task's policy group does not have: {}",
                            missing.join(", ")
                        ),
                    }
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let dim = |g: &[(&str, usize)]| g.iter().map(|(_, d)| d).sum::<usize>();
        let agents = spec
            .agents
            .iter()
            .zip(&own)
            .map(|(a, own)| AgentSpaces {
                action: a.action.clone(),
                policy_obs: BoxSpace::unbounded(dim(&own.policy)),
                critic_obs: BoxSpace::unbounded(dim(&own.critic)),
            })
            .collect();
        let own_spec = EnvSpec::new(
            spec.n_envs,
            agents,
            BoxSpace::unbounded(own.iter().map(|o| dim(&o.state)).sum()),
            spec.reward_terms.clone(),
        );
        Ok(Self {
            learner: load_checkpoint(path, &own_spec)?,
            name: format!(
                "{name} (reads {} of the task's {} policy terms)",
                own[0].policy.len(),
                task_terms[0].len()
            ),
            columns: Some(columns),
        })
    }
}

fn load_checkpoint(path: &Path, spec: &EnvSpec) -> Result<Box<dyn Learner>> {
    load_for_eval(path, spec).map_err(|e| BenchmarkError::Policy {
        policy: path.display().to_string(),
        message: e.to_string(),
    })
}

/// The observation layout of each agent of the run a checkpoint belongs to
/// (`<run>/checkpoints/<file>`, read from `<run>/config.resolved.yaml`) in a scene of the
/// task's `n_agents` robots; `None` for a checkpoint outside a run directory.
fn own_layout(path: &Path, n_agents: usize) -> Option<Vec<ObsLayout>> {
    let run = path
        .parent()
        .and_then(Path::parent)
        .filter(|run| run.join("config.resolved.yaml").is_file())?;
    // A run whose config no longer loads here (its data folder moved, say) is loaded as a
    // bare checkpoint: that works whenever its observations are the task's.
    let layout = interplay_experiment::load_run(run, &[])
        .map_err(|e| e.to_string())
        .and_then(|exp| {
            let robots = exp
                .resolved
                .robots_for(n_agents)
                .map_err(|e| e.to_string())?;
            observation_layouts_of(&exp.experiment.env, &robots).map_err(|e| e.to_string())
        });
    match layout {
        Ok(layout) => Some(layout),
        Err(e) => {
            tracing::warn!(
                "{}: cannot read its run's observations: {e}",
                run.join("config.resolved.yaml").display()
            );
            None
        }
    }
}

/// The columns of the task's per-agent observation (`task` terms in order) that hold the
/// `own` terms, in `own`'s order; `None` when a term (name and size) is not in `task`.
pub fn subset_columns(task: &[(&str, usize)], own: &[(&str, usize)]) -> Option<Vec<usize>> {
    let mut offsets = Vec::with_capacity(task.len());
    let mut at = 0;
    for (_, d) in task {
        offsets.push(at);
        at += d;
    }
    let mut columns = Vec::new();
    for term in own {
        let i = task.iter().position(|t| t == term)?;
        columns.extend(offsets[i]..offsets[i] + term.1);
    }
    Some(columns)
}

impl Policy for TrainedPolicy {
    fn name(&self) -> String {
        self.name.clone()
    }
    fn act(&mut self, spec: &EnvSpec, policy_obs: &[f32]) -> Result<Vec<f32>> {
        let picked: Vec<f32>;
        let obs = match &self.columns {
            None => policy_obs,
            Some(cols) => {
                // Rows of the policy's own width (its widest agent's), padded with zeros.
                let width = cols.iter().map(Vec::len).max().unwrap_or(0);
                picked = policy_obs
                    .chunks_exact(spec.policy_dim())
                    .enumerate()
                    .flat_map(|(i, row)| {
                        let cols = &cols[i % cols.len()];
                        let pad = width - cols.len();
                        cols.iter()
                            .map(|&c| row[c])
                            .chain(std::iter::repeat_n(0.0, pad))
                    })
                    .collect();
                &picked
            }
        };
        self.learner
            .act_deterministic(obs)
            .map_err(|e| BenchmarkError::Policy {
                policy: self.name.clone(),
                message: e.to_string(),
            })
    }
}

#[cfg(test)]
mod tests {
    use super::{Policy, RandomPolicy, subset_columns};
    use interplay_algos::testenvs::hetero::VecHeteroRendezvous;
    use interplay_core::env::VecMultiAgentEnv;

    #[test]
    fn random_actions_leave_a_narrower_agents_padding_at_zero() {
        let env = VecHeteroRendezvous::new(3);
        let acts = RandomPolicy::new(1).act(env.spec(), &[]).expect("act");
        assert_eq!(acts.len(), 3 * 2 * 3);
        for (i, row) in acts.chunks(3).enumerate() {
            // Agent 0 acts in 2 dims, agent 1 in 3.
            let own = [2, 3][i % 2];
            assert!(row[..own].iter().all(|v| *v != 0.0) && row[own..].iter().all(|v| *v == 0.0));
        }
    }

    #[test]
    fn subset_columns_follow_the_policys_order() {
        // Task: a (2 values), b (3), c (1); columns 0-1, 2-4, 5.
        let task = [("a", 2), ("b", 3), ("c", 1)];
        assert_eq!(
            subset_columns(&task, &[("c", 1), ("a", 2)]),
            Some(vec![5, 0, 1])
        );
        assert_eq!(subset_columns(&task, &[("b", 3)]), Some(vec![2, 3, 4]));
        assert_eq!(subset_columns(&task, &[("d", 1)]), None, "not offered");
        assert_eq!(subset_columns(&task, &[("b", 2)]), None, "another size");
    }
}
