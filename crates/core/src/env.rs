//! The vectorized multi-agent environment contract that every learner trains against.
//!
//! One [`VecMultiAgentEnv`] holds `n_envs` independent scenes with the same `n_agents` agents each
//! (named `humanoid_0`, `humanoid_1`, ...). All arrays are flat, row-major `f32` (or `bool`) slices
//! in caller-owned buffers ([`StepOutput`]), so a step allocates nothing.
//!
//! # Layouts
//! | buffer | shape |
//! |---|---|
//! | actions (input) | `[n_envs, n_agents, act_dim]` |
//! | `policy_obs`, `final_policy_obs` | `[n_envs, n_agents, policy_dim]` |
//! | `critic_obs`, `final_critic_obs` | `[n_envs, n_agents, critic_dim]` |
//! | `state`, `final_state` | `[n_envs, state_dim]` (global state for a centralized critic) |
//! | `rewards`, `terminated`, `truncated`, `active` | `[n_envs, n_agents]` |
//! | `episode_done` | `[n_envs]` |
//!
//! # Step order and auto-reset
//! `step(actions)` for each env `e`:
//! 1. applies the actions of the agents that were active, advances the scene one control step;
//! 2. writes `rewards[e, a]` for that transition (0 for agents that were already inactive);
//! 3. writes `terminated[e, a]` (the agent's own episode ended in a terminal state: no bootstrap)
//!    and `truncated[e, a]` (a time limit or external cut: bootstrap from the final observation).
//!    Truncation is per env: when set, it is set for every agent still active in `e`;
//! 4. the episode of `e` ends (`episode_done[e] = true`) when it is truncated or every agent has
//!    terminated. Then the env copies the pre-reset observations into `final_policy_obs`,
//!    `final_critic_obs`, `final_state` (rows of other envs are left unspecified), appends the
//!    episode statistics to `episode_info`, and **auto-resets** `e`: `policy_obs`, `critic_obs`,
//!    `state` hold the first observation of the next episode and `active[e, ·] = true`;
//! 5. otherwise the observations are the next ones. An agent that terminated while its partner
//!    goes on is *dead*: `active[e, a] = false` from then until the reset; its observation rows
//!    are whatever the env chooses (learners mask them out: MAPPO's death masking).
//!    For such an agent `final_policy_obs[e, a]` / `final_critic_obs[e, a]` hold its observation
//!    at termination on the step it terminated.
//!
//! `reset(seed)` seeds every env deterministically from `seed` (env `e` from `(seed, e)`), writes
//! the first observations, sets `active` to true and clears the flags and `episode_info`.

use std::collections::BTreeMap;

use thiserror::Error;

use crate::spaces::BoxSpace;

/// Prefix of agent names: agents are `humanoid_0`, `humanoid_1`, ...
pub const AGENT_PREFIX: &str = "humanoid";

/// Standard `episode_info` key: the episode's undiscounted return per agent.
pub const INFO_RETURN: &str = "episode/return";
/// `episode_info` key of envs with reward scales that change during training (a
/// curriculum): the return with every scale at 1, comparable across training.
pub const INFO_RETURN_UNSCALED: &str = "episode/return_unscaled";
/// Standard `episode_info` key: the episode's length in control steps.
pub const INFO_LENGTH: &str = "episode/length";
/// Episode-info key: 1 if the agent's episode ended in a termination (a fall or another
/// failure), 0 if it reached the clip end or the time limit; its mean is the fall fraction.
pub const INFO_FELL: &str = "episode/fell";
/// Prefix of per-reward-term episode sums in `episode_info`: `episode_reward/<term>`.
pub const INFO_TERM_PREFIX: &str = "episode_reward/";

/// The names `humanoid_0 .. humanoid_{n-1}`.
pub fn agent_names(n_agents: usize) -> Vec<String> {
    (0..n_agents)
        .map(|i| format!("{AGENT_PREFIX}_{i}"))
        .collect()
}

/// Errors an env reports from `reset` / `step`.
#[derive(Debug, Error)]
pub enum EnvError {
    /// The action buffer does not have `n_envs * n_agents * act_dim` elements.
    #[error("actions: got {got} values, expected {want} (n_envs x n_agents x act_dim)")]
    ActionShape {
        /// Length given.
        got: usize,
        /// Length expected.
        want: usize,
    },
    /// An output buffer has the wrong length for this env.
    #[error("step output buffer `{buffer}`: length {got}, expected {want}")]
    BufferShape {
        /// Buffer name.
        buffer: &'static str,
        /// Length given.
        got: usize,
        /// Length expected.
        want: usize,
    },
    /// A NaN or infinite value was produced or received.
    #[error("non-finite {what} in env {env}, agent {agent}")]
    NonFinite {
        /// What was non-finite (e.g. `"action"`, `"observation"`).
        what: &'static str,
        /// Env index.
        env: usize,
        /// Agent index.
        agent: usize,
    },
    /// A schedule state that does not fit this env (see `set_schedule_state`).
    #[error("schedule state: {0}")]
    Schedule(String),
    /// A failure inside the env's backend (physics, data loading, ...).
    #[error("env backend: {0}")]
    Backend(String),
}

/// The spaces of one agent.
#[derive(Debug, Clone, PartialEq)]
pub struct AgentSpaces {
    /// Action space.
    pub action: BoxSpace,
    /// Observation space of the `policy` group.
    pub policy_obs: BoxSpace,
    /// Observation space of the `critic` group (asymmetric / privileged).
    pub critic_obs: BoxSpace,
}

impl AgentSpaces {
    /// The spaces widened to the row widths `(act, policy, critic)` (see [`BoxSpace::padded`]).
    fn padded(&self, (act, policy, critic): (usize, usize, usize)) -> Self {
        Self {
            action: self.action.padded(act),
            policy_obs: self.policy_obs.padded(policy),
            critic_obs: self.critic_obs.padded(critic),
        }
    }
}

/// Static description of a vectorized multi-agent env.
///
/// Agents may differ (two robots with different joint counts): [`EnvSpec::agents`] holds each
/// agent's own spaces. The flat buffers give every agent a row of the same width, that of the
/// widest agent: agent `a`'s values are the first `agents[a]` dims of its row, and the rest are
/// zeros (observations) or ignored (actions; their bounds are `[0, 0]`). When all agents share
/// their spaces the rows are exactly those spaces.
#[derive(Debug, Clone)]
pub struct EnvSpec {
    /// Number of independent scenes.
    pub n_envs: usize,
    /// Agent names, `humanoid_0`, `humanoid_1`, ... (see [`agent_names`]).
    pub agent_names: Vec<String>,
    /// Each agent's own spaces, `agents[a]`.
    pub agents: Vec<AgentSpaces>,
    /// The action space of one row (every agent's, padded to the widest).
    pub action_space: BoxSpace,
    /// The `policy` observation space of one row.
    pub policy_obs_space: BoxSpace,
    /// The `critic` observation space of one row.
    pub critic_obs_space: BoxSpace,
    /// Global state space per env (input of a centralized critic).
    pub state_space: BoxSpace,
    /// Names of the reward terms reported in `episode_info` as `episode_reward/<term>`.
    pub reward_terms: Vec<String>,
}

impl EnvSpec {
    /// The spec of `n_envs` scenes whose agents have the spaces `agents` (one entry per agent,
    /// named `humanoid_0`, ...); the row spaces are derived from them.
    pub fn new(
        n_envs: usize,
        agents: Vec<AgentSpaces>,
        state_space: BoxSpace,
        reward_terms: Vec<String>,
    ) -> Self {
        let widest = |f: fn(&AgentSpaces) -> &BoxSpace| {
            agents.iter().map(|a| f(a).flat_dim()).max().unwrap_or(0)
        };
        let widths = (
            widest(|a| &a.action),
            widest(|a| &a.policy_obs),
            widest(|a| &a.critic_obs),
        );
        // A row's bounds: the agents' own where all agree, the padded union otherwise.
        let row = match agents.first() {
            Some(first) if agents.iter().all(|a| a == first) => first.clone(),
            Some(_) => {
                let padded: Vec<AgentSpaces> = agents.iter().map(|a| a.padded(widths)).collect();
                let hull = |f: fn(&AgentSpaces) -> &BoxSpace| hull(padded.iter().map(f));
                AgentSpaces {
                    action: hull(|a| &a.action),
                    policy_obs: hull(|a| &a.policy_obs),
                    critic_obs: hull(|a| &a.critic_obs),
                }
            }
            None => AgentSpaces {
                action: BoxSpace::unbounded(0),
                policy_obs: BoxSpace::unbounded(0),
                critic_obs: BoxSpace::unbounded(0),
            },
        };
        Self {
            n_envs,
            agent_names: agent_names(agents.len()),
            agents,
            action_space: row.action,
            policy_obs_space: row.policy_obs,
            critic_obs_space: row.critic_obs,
            state_space,
            reward_terms,
        }
    }

    /// Number of agents per env.
    pub fn n_agents(&self) -> usize {
        self.agent_names.len()
    }
    /// Whether every agent has the same spaces (one network can serve them all).
    pub fn agents_alike(&self) -> bool {
        self.agents.windows(2).all(|w| w[0] == w[1])
    }
    /// Flat action dimension of one row (the widest agent's).
    pub fn act_dim(&self) -> usize {
        self.action_space.flat_dim()
    }
    /// Flat `policy` observation dimension of one row.
    pub fn policy_dim(&self) -> usize {
        self.policy_obs_space.flat_dim()
    }
    /// Flat `critic` observation dimension of one row.
    pub fn critic_dim(&self) -> usize {
        self.critic_obs_space.flat_dim()
    }
    /// Flat global-state dimension per env.
    pub fn state_dim(&self) -> usize {
        self.state_space.flat_dim()
    }
    /// Agent `a`'s spaces widened to the row widths (bounds `[0, 0]` past its own dims).
    pub fn agent_row(&self, a: usize) -> AgentSpaces {
        let widths = (self.act_dim(), self.policy_dim(), self.critic_dim());
        self.agents[a].padded(widths)
    }
    /// Clamps a batch of actions `[.., n_agents, act_dim]` into each agent's own action space,
    /// setting the padding of narrower agents to 0.
    pub fn clip_actions(&self, actions: &mut [f32]) {
        if self.agents_alike() {
            return self.action_space.clip_batch(actions);
        }
        let rows: Vec<BoxSpace> = (0..self.n_agents())
            .map(|a| self.agent_row(a).action)
            .collect();
        self.for_each_action_row(actions, |a, row| rows[a].clip_batch(row));
    }
    /// Sets the padding of narrower agents in a batch of actions `[.., n_agents, act_dim]` to
    /// 0, leaving every agent's own values as they are (a no-op when the agents are alike).
    pub fn zero_action_padding(&self, actions: &mut [f32]) {
        if self.agents_alike() {
            return;
        }
        self.for_each_action_row(actions, |a, row| {
            let own = self.agents[a].action.flat_dim().min(row.len());
            row[own..].fill(0.0);
        });
    }
    /// Calls `f(agent, row)` on every agent's row of a batch `[.., n_agents, act_dim]`.
    fn for_each_action_row(&self, actions: &mut [f32], mut f: impl FnMut(usize, &mut [f32])) {
        let (n, width) = (self.n_agents().max(1), self.act_dim().max(1));
        for (i, row) in actions.chunks_mut(width).enumerate() {
            f(i % n, row);
        }
    }
}

/// The smallest box holding every one of `spaces` (all of one width).
fn hull<'a>(spaces: impl Iterator<Item = &'a BoxSpace>) -> BoxSpace {
    let mut spaces = spaces.peekable();
    let width = spaces.peek().map_or(0, |s| s.flat_dim());
    let (mut low, mut high) = (vec![f32::INFINITY; width], vec![f32::NEG_INFINITY; width]);
    for s in spaces {
        low.iter_mut()
            .zip(s.low())
            .for_each(|(l, v)| *l = l.min(*v));
        high.iter_mut()
            .zip(s.high())
            .for_each(|(h, v)| *h = h.max(*v));
    }
    BoxSpace::new(low, high, vec![width]).unwrap_or_else(|_| BoxSpace::unbounded(width))
}

/// Statistics of the episodes that finished on the last step.
///
/// A map `key → values`, one value per agent of each finished env, ordered env-major
/// (`[env_i agent_0, env_i agent_1, env_j agent_0, ...]`). Standard keys: [`INFO_RETURN`],
/// [`INFO_LENGTH`], and `episode_reward/<term>` per reward term. Keys persist across steps
/// (only the value vectors are cleared) so steady-state stepping does not allocate.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct EpisodeInfo {
    values: BTreeMap<String, Vec<f32>>,
}

impl EpisodeInfo {
    /// Clears every value vector, keeping keys and capacity.
    pub fn clear(&mut self) {
        self.values.values_mut().for_each(Vec::clear);
    }
    /// Appends one value under `key`.
    pub fn push(&mut self, key: &str, value: f32) {
        match self.values.get_mut(key) {
            Some(v) => v.push(value),
            None => {
                self.values.insert(key.to_owned(), vec![value]);
            }
        }
    }
    /// Values under `key` (empty if none this step).
    pub fn get(&self, key: &str) -> &[f32] {
        self.values.get(key).map_or(&[], Vec::as_slice)
    }
    /// Iterates over the keys that have values this step.
    pub fn iter(&self) -> impl Iterator<Item = (&str, &[f32])> {
        self.values
            .iter()
            .filter(|(_, v)| !v.is_empty())
            .map(|(k, v)| (k.as_str(), v.as_slice()))
    }
    /// Whether no episode finished on the last step.
    pub fn is_empty(&self) -> bool {
        self.values.values().all(Vec::is_empty)
    }
}

/// Caller-owned output buffers of [`VecMultiAgentEnv::reset`] and [`VecMultiAgentEnv::step`]
/// (layouts in the [module docs](self)).
#[derive(Debug, Clone)]
pub struct StepOutput {
    /// `[n_envs, n_agents, policy_dim]`: observations of the `policy` group.
    pub policy_obs: Vec<f32>,
    /// `[n_envs, n_agents, critic_dim]`: observations of the `critic` group.
    pub critic_obs: Vec<f32>,
    /// `[n_envs, state_dim]`: global state.
    pub state: Vec<f32>,
    /// `[n_envs, n_agents]`: reward of the last transition.
    pub rewards: Vec<f32>,
    /// `[n_envs, n_agents]`: the agent's episode ended in a terminal state this step.
    pub terminated: Vec<bool>,
    /// `[n_envs, n_agents]`: the episode was cut (time limit) this step; bootstrap.
    pub truncated: Vec<bool>,
    /// `[n_envs, n_agents]`: the agent is alive in the returned observation.
    pub active: Vec<bool>,
    /// `[n_envs]`: the env's episode ended this step and the env was auto-reset.
    pub episode_done: Vec<bool>,
    /// `[n_envs, n_agents, policy_dim]`: pre-reset / at-termination policy observation.
    pub final_policy_obs: Vec<f32>,
    /// `[n_envs, n_agents, critic_dim]`: pre-reset / at-termination critic observation.
    pub final_critic_obs: Vec<f32>,
    /// `[n_envs, state_dim]`: pre-reset global state (rows of envs with `episode_done`).
    pub final_state: Vec<f32>,
    /// Statistics of episodes that finished this step.
    pub episode_info: EpisodeInfo,
}

impl StepOutput {
    /// Zeroed buffers sized for `spec`.
    pub fn new(spec: &EnvSpec) -> Self {
        let (e, a) = (spec.n_envs, spec.n_agents());
        Self {
            policy_obs: vec![0.0; e * a * spec.policy_dim()],
            critic_obs: vec![0.0; e * a * spec.critic_dim()],
            state: vec![0.0; e * spec.state_dim()],
            rewards: vec![0.0; e * a],
            terminated: vec![false; e * a],
            truncated: vec![false; e * a],
            active: vec![true; e * a],
            episode_done: vec![false; e],
            final_policy_obs: vec![0.0; e * a * spec.policy_dim()],
            final_critic_obs: vec![0.0; e * a * spec.critic_dim()],
            final_state: vec![0.0; e * spec.state_dim()],
            episode_info: EpisodeInfo::default(),
        }
    }

    /// Checks every buffer length against `spec` (for envs to call on entry).
    pub fn check(&self, spec: &EnvSpec) -> Result<(), EnvError> {
        let (e, a) = (spec.n_envs, spec.n_agents());
        let want = [
            (
                "policy_obs",
                self.policy_obs.len(),
                e * a * spec.policy_dim(),
            ),
            (
                "critic_obs",
                self.critic_obs.len(),
                e * a * spec.critic_dim(),
            ),
            ("state", self.state.len(), e * spec.state_dim()),
            ("rewards", self.rewards.len(), e * a),
            ("terminated", self.terminated.len(), e * a),
            ("truncated", self.truncated.len(), e * a),
            ("active", self.active.len(), e * a),
            ("episode_done", self.episode_done.len(), e),
            (
                "final_policy_obs",
                self.final_policy_obs.len(),
                e * a * spec.policy_dim(),
            ),
            (
                "final_critic_obs",
                self.final_critic_obs.len(),
                e * a * spec.critic_dim(),
            ),
            ("final_state", self.final_state.len(), e * spec.state_dim()),
        ];
        match want.into_iter().find(|(_, got, want)| got != want) {
            Some((buffer, got, want)) => Err(EnvError::BufferShape { buffer, got, want }),
            None => Ok(()),
        }
    }

    /// Clears per-step flags, rewards and `episode_info` (envs call this at the start of a step).
    pub fn begin_step(&mut self) {
        self.rewards.fill(0.0);
        self.terminated.fill(false);
        self.truncated.fill(false);
        self.episode_done.fill(false);
        self.episode_info.clear();
    }
}

/// A batch of `n_envs` multi-agent scenes stepped together (contract in the [module docs](self)).
pub trait VecMultiAgentEnv {
    /// Spaces, sizes and agent names.
    fn spec(&self) -> &EnvSpec;

    /// Resets every env from `seed` and writes the first observations into `out`.
    fn reset(&mut self, seed: u64, out: &mut StepOutput) -> Result<(), EnvError>;

    /// Steps every env with `actions` (`[n_envs, n_agents, act_dim]`, contiguous) and writes the
    /// results into `out`, auto-resetting envs whose episode ended.
    fn step(&mut self, actions: &[f32], out: &mut StepOutput) -> Result<(), EnvError>;

    /// Called by the learner once after every training iteration: envs with schedules (a
    /// curriculum) advance them here. Returns `(metric name, value)` pairs to log.
    fn end_iteration(&mut self) -> Vec<(String, f64)> {
        Vec::new()
    }

    /// The schedule state that checkpoints save so a resumed run continues it exactly
    /// (empty for envs without schedules).
    fn schedule_state(&self) -> Vec<f64> {
        Vec::new()
    }

    /// Restores [`VecMultiAgentEnv::schedule_state`]; a state of the wrong length is an error.
    fn set_schedule_state(&mut self, state: &[f64]) -> Result<(), EnvError> {
        if state.is_empty() {
            Ok(())
        } else {
            Err(EnvError::Schedule(format!(
                "this env has no schedule, got {} values",
                state.len()
            )))
        }
    }
}

/// Checks the action length and finiteness (for envs to call on entry to `step`).
pub fn check_actions(spec: &EnvSpec, actions: &[f32]) -> Result<(), EnvError> {
    let want = spec.n_envs * spec.n_agents() * spec.act_dim();
    if actions.len() != want {
        return Err(EnvError::ActionShape {
            got: actions.len(),
            want,
        });
    }
    let per_agent = spec.act_dim().max(1);
    match actions.iter().position(|v| !v.is_finite()) {
        Some(i) => {
            let agent_flat = i / per_agent;
            let (env, agent) = (agent_flat / spec.n_agents(), agent_flat % spec.n_agents());
            Err(EnvError::NonFinite {
                what: "action",
                env,
                agent,
            })
        }
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn agent(act: usize, policy: usize, critic: usize) -> AgentSpaces {
        AgentSpaces {
            action: BoxSpace::uniform(act, -1.0, 1.0).expect("valid"),
            policy_obs: BoxSpace::unbounded(policy),
            critic_obs: BoxSpace::unbounded(critic),
        }
    }

    fn spec() -> EnvSpec {
        let agents = vec![agent(4, 5, 6); 2];
        EnvSpec::new(3, agents, BoxSpace::unbounded(7), vec!["alive".into()])
    }

    #[test]
    fn agents_of_different_widths_share_rows_of_the_widest() {
        let mut narrow = agent(2, 5, 3);
        narrow.action = BoxSpace::uniform(2, -0.5, 2.0).expect("valid");
        let s = EnvSpec::new(
            1,
            vec![narrow, agent(3, 4, 6)],
            BoxSpace::unbounded(1),
            vec![],
        );
        assert!(!s.agents_alike());
        assert_eq!((s.act_dim(), s.policy_dim(), s.critic_dim()), (3, 5, 6));
        assert_eq!(s.agent_names, ["humanoid_0", "humanoid_1"]);
        // A row's bounds hold every agent's padded row.
        assert_eq!(s.action_space.low(), [-1.0, -1.0, -1.0]);
        assert_eq!(s.action_space.high(), [2.0, 2.0, 1.0]);
        assert_eq!(s.agent_row(0).action.high(), [2.0, 2.0, 0.0]);
        // Each agent is clipped into its own space; the narrow agent's padding becomes 0.
        let mut a = [9.0, -9.0, 9.0, 9.0, -9.0, 9.0];
        s.clip_actions(&mut a);
        assert_eq!(a, [2.0, -0.5, 0.0, 1.0, -1.0, 1.0]);
        // Zeroing the padding keeps every agent's own values, unclipped.
        let mut a = [9.0, -9.0, 9.0, 9.0, -9.0, 9.0];
        s.zero_action_padding(&mut a);
        assert_eq!(a, [9.0, -9.0, 0.0, 9.0, -9.0, 9.0]);
        assert_eq!(StepOutput::new(&s).policy_obs.len(), 2 * 5);
    }

    #[test]
    fn padding_of_alike_agents_is_left_alone() {
        let s = spec();
        let mut a = vec![5.0; 3 * 2 * 4];
        s.zero_action_padding(&mut a);
        assert!(a.iter().all(|v| *v == 5.0));
    }

    #[test]
    fn names_and_buffer_sizes() {
        let s = spec();
        assert_eq!(s.agent_names, ["humanoid_0", "humanoid_1"]);
        let mut out = StepOutput::new(&s);
        assert_eq!(out.policy_obs.len(), 3 * 2 * 5);
        assert_eq!(out.state.len(), 3 * 7);
        out.check(&s).expect("sizes match");
        out.rewards.pop();
        let err = out.check(&s).unwrap_err();
        assert!(matches!(
            err,
            EnvError::BufferShape {
                buffer: "rewards",
                got: 5,
                want: 6
            }
        ));
    }

    #[test]
    fn action_checks_name_env_and_agent() {
        let s = spec();
        let mut a = vec![0.0; 3 * 2 * 4];
        check_actions(&s, &a).expect("ok");
        a[4 * 3 + 1] = f32::NAN; // env 1, agent 1
        let err = check_actions(&s, &a).unwrap_err();
        assert!(matches!(
            err,
            EnvError::NonFinite {
                env: 1,
                agent: 1,
                ..
            }
        ));
        assert!(matches!(
            check_actions(&s, &a[1..]),
            Err(EnvError::ActionShape { .. })
        ));
    }

    #[test]
    fn episode_info_keeps_keys_and_clears_values() {
        let mut info = EpisodeInfo::default();
        info.push(INFO_RETURN, 1.0);
        info.push(INFO_RETURN, 2.0);
        assert_eq!(info.get(INFO_RETURN), [1.0, 2.0]);
        info.clear();
        assert!(info.is_empty());
        assert_eq!(info.iter().count(), 0);
        assert!(info.get("missing").is_empty());
    }
}
