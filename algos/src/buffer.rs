//! Rollout storage over (agents × steps × envs), agent-major.
//!
//! Row of (agent `a`, step `t`, env `e`): `a·T·E + t·E + e`. A *sample* is a (step, env) pair
//! `s = t·E + e`; a mini-batch of samples gathers all agents' rows as agent-major blocks, the
//! layout [`crate::policy::ActorCritic`] expects.

/// Per-row rollout data.
#[derive(Debug, Clone, Default)]
pub struct RolloutBuffer {
    /// Agents.
    pub n_agents: usize,
    /// Steps `T`.
    pub n_steps: usize,
    /// Envs `E`.
    pub n_envs: usize,
    /// Actor input width.
    pub actor_dim: usize,
    /// Critic input width.
    pub critic_dim: usize,
    /// Action width.
    pub act_dim: usize,
    /// `[rows, actor_dim]` normalized actor inputs.
    pub actor_in: Vec<f32>,
    /// `[rows, critic_dim]` normalized critic inputs.
    pub critic_in: Vec<f32>,
    /// `[rows, act_dim]` sampled (unclipped) actions.
    pub actions: Vec<f32>,
    /// `[rows, act_dim]` action means at collection (for the KL of the adaptive schedule).
    pub means: Vec<f32>,
    /// `[rows]` log-probabilities at collection.
    pub log_probs: Vec<f32>,
    /// `[rows]` denormalized values at collection.
    pub values: Vec<f32>,
    /// `[rows]` rewards.
    pub rewards: Vec<f32>,
    /// `[rows]` episode boundary after this step (terminated, truncated or inactive).
    pub ends: Vec<bool>,
    /// `[rows]` truncation after this step.
    pub truncated: Vec<bool>,
    /// `[rows]` denormalized value of the final observation (truncated rows).
    pub final_values: Vec<f32>,
    /// `[rows]` agent alive at this step (death mask).
    pub active: Vec<bool>,
    /// `[rows]` GAE advantages.
    pub advantages: Vec<f32>,
    /// `[rows]` returns (advantage + value).
    pub returns: Vec<f32>,
}

impl RolloutBuffer {
    /// Zeroed storage.
    pub fn new(
        n_agents: usize,
        n_steps: usize,
        n_envs: usize,
        actor_dim: usize,
        critic_dim: usize,
        act_dim: usize,
    ) -> Self {
        let rows = n_agents * n_steps * n_envs;
        Self {
            n_agents,
            n_steps,
            n_envs,
            actor_dim,
            critic_dim,
            act_dim,
            actor_in: vec![0.0; rows * actor_dim],
            critic_in: vec![0.0; rows * critic_dim],
            actions: vec![0.0; rows * act_dim],
            means: vec![0.0; rows * act_dim],
            log_probs: vec![0.0; rows],
            values: vec![0.0; rows],
            rewards: vec![0.0; rows],
            ends: vec![false; rows],
            truncated: vec![false; rows],
            final_values: vec![0.0; rows],
            active: vec![false; rows],
            advantages: vec![0.0; rows],
            returns: vec![0.0; rows],
        }
    }

    /// Total rows.
    pub fn rows(&self) -> usize {
        self.n_agents * self.n_steps * self.n_envs
    }

    /// Samples (step, env pairs).
    pub fn samples(&self) -> usize {
        self.n_steps * self.n_envs
    }

    /// Row index of (agent, step, env).
    pub fn row(&self, agent: usize, step: usize, env: usize) -> usize {
        (agent * self.n_steps + step) * self.n_envs + env
    }

    /// Row `r`'s sampled action.
    pub fn action(&self, r: usize) -> &[f32] {
        &self.actions[r * self.act_dim..(r + 1) * self.act_dim]
    }

    /// Row `r`'s action mean at collection.
    pub fn mean(&self, r: usize) -> &[f32] {
        &self.means[r * self.act_dim..(r + 1) * self.act_dim]
    }

    /// Stores one transition's policy side: the actor and critic inputs, the action, its
    /// mean and log-probability (row `r`).
    pub fn store_policy_row(&mut self, r: usize, row: PolicyRow<'_>) {
        let (da, dc, ad) = (self.actor_dim, self.critic_dim, self.act_dim);
        self.actor_in[r * da..(r + 1) * da].copy_from_slice(row.actor_in);
        self.critic_in[r * dc..(r + 1) * dc].copy_from_slice(row.critic_in);
        self.actions[r * ad..(r + 1) * ad].copy_from_slice(row.action);
        self.means[r * ad..(r + 1) * ad].copy_from_slice(row.mean);
        self.log_probs[r] = row.log_prob;
        self.values[r] = row.value;
        self.active[r] = row.active;
    }

    /// Row indices of `samples` as agent-major blocks.
    pub fn gather_rows(&self, samples: &[usize]) -> Vec<usize> {
        let per_agent = self.samples();
        (0..self.n_agents)
            .flat_map(|a| samples.iter().map(move |s| a * per_agent + s))
            .collect()
    }
}

/// What the policy saw and did for one (agent, step, env) row.
pub struct PolicyRow<'a> {
    /// Normalized actor input.
    pub actor_in: &'a [f32],
    /// Normalized critic input.
    pub critic_in: &'a [f32],
    /// Sampled (unclipped) action.
    pub action: &'a [f32],
    /// Action mean.
    pub mean: &'a [f32],
    /// Log-probability of `action`.
    pub log_prob: f32,
    /// Denormalized value.
    pub value: f32,
    /// Whether the agent was alive.
    pub active: bool,
}

/// Copies `width`-wide rows `rows` of `src` into a new vector.
pub fn gather<T: Copy>(src: &[T], width: usize, rows: &[usize]) -> Vec<T> {
    let mut out = Vec::with_capacity(rows.len() * width);
    for &r in rows {
        out.extend_from_slice(&src[r * width..(r + 1) * width]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_agent_major() {
        let b = RolloutBuffer::new(2, 3, 4, 1, 1, 1);
        assert_eq!(b.row(1, 2, 3), 12 + 2 * 4 + 3);
        assert_eq!(b.gather_rows(&[0, 5]), vec![0, 5, 12, 17]);
        assert_eq!(gather(&[1, 2, 3, 4, 5, 6], 2, &[2, 0]), vec![5, 6, 1, 2]);
    }
}
