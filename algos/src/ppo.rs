//! PPO / MAPPO on any [`VecMultiAgentEnv`], in the order one iteration runs:
//!
//! 1. [`Ppo::train_iteration`], the entry point: learning-rate schedule, rollout, update.
//! 2. `collect`: `n_steps` steps of every env; each (agent, step, env) row of the
//!    [`RolloutBuffer`] keeps the normalized network inputs, the action, its mean and
//!    log-probability, the value, the reward and the episode flags.
//! 3. `compute_advantages`: GAE per agent and env ([`crate::gae`]). A truncated episode
//!    bootstraps from the value of its final observation; a terminated one does not.
//! 4. `update`: `n_epochs` passes over shuffled mini-batches of (step, env) samples.
//! 5. `minibatch_step`: the clipped surrogate, value and entropy losses ([`crate::loss`]),
//!    one backward pass, global gradient clipping, one Adam step.
//!
//! MAPPO is this PPO with `network.critic_input = centralized`: the critic reads the global
//! state plus the agent id, and a dead agent's state is zeros. It usually runs with
//! `share_parameters = true`. `docs/ppo.md` lists the implementation details and every
//! logged metric.
//!
//! Agents whose spaces differ ([`EnvSpec::agents_alike`] is false: two robots of different
//! joint counts) get one actor and one critic each, of their own widths, and their own
//! observation normalizers. The buffer keeps the env's padded rows: each net reads its agent's
//! first dims, and log-probabilities, entropies and KLs cover the agent's own action dims.

use std::collections::BTreeMap;

use candle_core::{Device, Tensor};
use interplay_core::env::{
    AgentSpaces, EnvSpec, INFO_LENGTH, INFO_RETURN, INFO_RETURN_UNSCALED, StepOutput,
    VecMultiAgentEnv,
};
use interplay_core::spaces::BoxSpace;
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

use crate::buffer::{PolicyRow, RolloutBuffer, gather};
use crate::config::{BoundedObs, CriticInput, LrSchedule, PpoConfig};
use crate::distributions::{entropy, kl_raw, log_prob, log_prob_raw, sample_raw};
use crate::error::{AlgoError, Result};
use crate::gae::{GaeInputs, gae};
use crate::loss::{LossCoefs, LossInputs, ppo_loss};
use crate::normalizer::{RunningMeanStd, ValueNorm, bounds_scaling};
use crate::optim::{Adam, clip_grad_norm, collect_grads};
use crate::policy::{ActorCritic, NetDims};

/// Metrics of one iteration (CleanRL names plus `env/<key>` episode statistics).
pub type Metrics = BTreeMap<String, f64>;

/// The PPO learner: networks, optimizer, normalizers, generator, counters and the last
/// observation of the rollout (all of it is saved in checkpoints).
pub struct Ppo {
    pub(crate) cfg: PpoConfig,
    pub(crate) spec: EnvSpec,
    pub(crate) ac: ActorCritic,
    pub(crate) opt: Adam,
    /// Observation statistics: one for all agents, or one per agent when their spaces differ.
    pub(crate) obs_norms: Vec<RunningMeanStd>,
    /// Critic-input statistics: as `obs_norms` (one for a centralized critic's state).
    pub(crate) critic_norms: Vec<RunningMeanStd>,
    /// Per `obs_norms` entry, the features scaled by their bounds (`learner.ppo.bounded_obs`;
    /// empty: none).
    obs_fixed: Vec<Vec<Option<(f64, f64)>>>,
    /// The same for `critic_norms`.
    critic_fixed: Vec<Vec<Option<(f64, f64)>>>,
    pub(crate) value_norm: ValueNorm,
    pub(crate) rng: ChaCha8Rng,
    pub(crate) iteration: u64,
    pub(crate) env_steps: u64,
    pub(crate) last: Option<StepOutput>,
    /// Widths of the buffer's padded rows (the widest agent's).
    dims: NetDims,
    /// Each agent's own widths inside those rows.
    own: Vec<OwnWidths>,
    buf: RolloutBuffer,
}

/// One agent's own widths: the first entries of its padded rows that are its values.
#[derive(Debug, Clone, Copy)]
struct OwnWidths {
    /// Policy observation.
    policy: usize,
    /// Raw critic input: its critic observation, or the global state.
    critic: usize,
    /// Action.
    act: usize,
}

/// The statistics that serve agent `a`: the shared ones, or its own.
fn norm_of<T>(norms: &[T], a: usize) -> &T {
    &norms[if norms.len() == 1 { 0 } else { a }]
}

/// Merges the live rows of `x` (`[n, n_agents, row]`) into `norms`: all rows into a shared
/// one, or each agent's own first dims into its own.
fn update_rows(norms: &mut [RunningMeanStd], x: &[f32], row: usize, active: &[bool]) {
    if let [shared] = norms {
        return shared.update(x, Some(active));
    }
    let n_agents = norms.len();
    for (a, norm) in norms.iter_mut().enumerate() {
        let d = norm.dim();
        let rows: Vec<f32> = x
            .chunks_exact(row.max(1))
            .skip(a)
            .step_by(n_agents)
            .flat_map(|r| &r[..d])
            .copied()
            .collect();
        let keep: Vec<bool> = active.iter().skip(a).step_by(n_agents).copied().collect();
        norm.update(&rows, Some(&keep));
    }
}

impl Ppo {
    /// A fresh learner for envs shaped like `spec`.
    pub fn new(cfg: PpoConfig, spec: &EnvSpec, device: &Device) -> Result<Self> {
        cfg.validate()?;
        let n_agents = spec.n_agents();
        if n_agents == 0 || spec.n_envs == 0 {
            return Err(AlgoError::Mismatch("env has no agents or no envs".into()));
        }
        if spec.agents.len() != n_agents {
            return Err(AlgoError::Mismatch(format!(
                "env spec names {n_agents} agents but has spaces for {}",
                spec.agents.len()
            )));
        }
        let central = cfg.network.critic_input == CriticInput::Centralized;
        let critic_raw = if central {
            spec.state_dim()
        } else {
            spec.critic_dim()
        };
        let dims = NetDims::new(
            &cfg.network,
            n_agents,
            spec.policy_dim(),
            critic_raw,
            spec.act_dim(),
        );
        let own: Vec<OwnWidths> = spec
            .agents
            .iter()
            .map(|s| OwnWidths {
                policy: s.policy_obs.flat_dim(),
                critic: if central {
                    spec.state_dim()
                } else {
                    s.critic_obs.flat_dim()
                },
                act: s.action.flat_dim(),
            })
            .collect();
        let alike = spec.agents_alike();
        let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
        // Agents that differ cannot share a net: each gets its own, whatever
        // `share_parameters` says.
        let ac = if alike {
            ActorCritic::new(&cfg.network, n_agents, dims, &mut rng, device)?
        } else {
            let per_agent: Vec<NetDims> = own
                .iter()
                .map(|w| NetDims::new(&cfg.network, n_agents, w.policy, w.critic, w.act))
                .collect();
            ActorCritic::per_agent(&cfg.network, &per_agent, &mut rng, device)?
        };
        let norms = |shared: bool, row: usize, width: fn(&OwnWidths) -> usize| {
            if shared {
                vec![RunningMeanStd::new(row)]
            } else {
                own.iter().map(|w| RunningMeanStd::new(width(w))).collect()
            }
        };
        let obs_norms = norms(alike, spec.policy_dim(), |w| w.policy);
        let critic_norms = norms(alike || central, critic_raw, |w| w.critic);
        // Each normalizer's space: the row's when shared, the agent's own otherwise.
        let by_bounds = cfg.bounded_obs == Some(BoundedObs::Bounds);
        let fixed = |shared: &BoxSpace, own: fn(&AgentSpaces) -> &BoxSpace, n: usize| {
            let spaces: Vec<&BoxSpace> = if n == 1 {
                vec![shared]
            } else {
                spec.agents.iter().map(own).collect()
            };
            (spaces.into_iter())
                .map(|b| match by_bounds {
                    true => bounds_scaling(b.low(), b.high()),
                    false => Vec::new(),
                })
                .collect::<Vec<_>>()
        };
        let obs_fixed = fixed(&spec.policy_obs_space, |a| &a.policy_obs, obs_norms.len());
        let critic_shared = match central {
            true => &spec.state_space,
            false => &spec.critic_obs_space,
        };
        let critic_fixed = fixed(critic_shared, |a| &a.critic_obs, critic_norms.len());
        let opt = Adam::new(ac.vars(), cfg.learning_rate, cfg.adam_eps);
        let buf = RolloutBuffer::new(
            n_agents,
            cfg.n_steps,
            spec.n_envs,
            dims.actor_in,
            dims.critic_in,
            dims.act,
        );
        Ok(Self {
            obs_norms,
            critic_norms,
            obs_fixed,
            critic_fixed,
            value_norm: ValueNorm::default(),
            cfg,
            spec: spec.clone(),
            ac,
            opt,
            rng,
            iteration: 0,
            env_steps: 0,
            last: None,
            dims,
            own,
            buf,
        })
    }

    /// One PPO iteration: rollout, advantages, `n_epochs × n_minibatches` updates.
    pub fn train_iteration(&mut self, env: &mut dyn VecMultiAgentEnv) -> Result<Metrics> {
        if self.cfg.lr_schedule == LrSchedule::Linear {
            let frac = 1.0 - self.iteration as f64 / self.cfg.anneal_iterations.max(1) as f64;
            self.opt.settings.lr = self.cfg.learning_rate * frac.max(0.0);
        }
        let start = std::time::Instant::now();
        let mut metrics = self.collect(env)?;
        let sps =
            (self.cfg.n_steps * self.spec.n_envs) as f64 / start.elapsed().as_secs_f64().max(1e-9);
        metrics.extend(self.update()?);
        metrics.insert("charts/SPS".into(), sps);
        metrics.insert("charts/learning_rate".into(), self.opt.settings.lr);
        metrics.insert("charts/global_step".into(), self.env_steps as f64);
        self.iteration += 1;
        Ok(metrics)
    }

    /// Collects `n_steps` transitions from every env into the buffer, then their advantages;
    /// returns the episode statistics of the episodes that ended.
    fn collect(&mut self, env: &mut dyn VecMultiAgentEnv) -> Result<Metrics> {
        let (n_agents, n_envs, act_dim) = (self.spec.n_agents(), self.spec.n_envs, self.dims.act);
        // The rollout continues from where the last one stopped (envs are not reset between
        // iterations, as in CleanRL and rsl_rl); only the first one resets.
        let mut out = match self.last.take() {
            Some(o) => o,
            None => {
                let mut o = StepOutput::new(&self.spec);
                env.reset(self.cfg.seed, &mut o)?;
                self.update_normalizers(&o);
                o
            }
        };
        // The std is a parameter, constant during the rollout.
        let log_stds: Vec<Vec<f32>> = (0..self.ac.actors.len())
            .map(|k| self.ac.log_std_values(k))
            .collect::<Result<_>>()?;
        let mut episodes: BTreeMap<String, (f64, usize)> = BTreeMap::new();
        let mut env_actions = vec![0.0_f32; n_envs * n_agents * act_dim];
        let mut action = vec![0.0_f32; act_dim];
        for t in 0..self.cfg.n_steps {
            let active = out.active.clone();
            let actor_in = self.actor_inputs(&out.policy_obs, n_envs);
            let critic_in = self.critic_inputs(&out.critic_obs, &out.state, &active, n_envs);
            let means = self.ac.infer_means(&actor_in, n_envs)?;
            let values = self.denorm_values(self.ac.infer_values(&critic_in, n_envs)?);
            let (da, dc) = (self.dims.actor_in, self.dims.critic_in);
            for a in 0..n_agents {
                let log_std = &log_stds[self.ac.net_of(a)];
                // A narrower agent samples its own dims; its padding stays 0.
                let own = self.own[a].act;
                for e in 0..n_envs {
                    // Network outputs are agent-major (`a·E + e`), the env's layout is
                    // env-major (`e·A + a`).
                    let (net_row, env_row) = (a * n_envs + e, e * n_agents + a);
                    let mean = &means[net_row * act_dim..(net_row + 1) * act_dim];
                    sample_raw(&mean[..own], log_std, &mut self.rng, &mut action[..own]);
                    action[own..].fill(0.0);
                    let r = self.buf.row(a, t, e);
                    self.buf.store_policy_row(
                        r,
                        PolicyRow {
                            actor_in: &actor_in[net_row * da..(net_row + 1) * da],
                            critic_in: &critic_in[net_row * dc..(net_row + 1) * dc],
                            action: &action,
                            mean,
                            log_prob: log_prob_raw(&action[..own], &mean[..own], log_std),
                            value: values[net_row],
                            active: active[env_row],
                        },
                    );
                    env_actions[env_row * act_dim..(env_row + 1) * act_dim]
                        .copy_from_slice(&action);
                }
            }
            // The buffer keeps the unclipped sample (its log-probability is the one the
            // update recomputes); only the env sees the clipped action.
            self.spec.clip_actions(&mut env_actions);
            env.step(&env_actions, &mut out)?;
            self.record_step(t, &out, &active)?;
            for (k, v) in out.episode_info.iter() {
                let entry = episodes.entry(k.to_owned()).or_insert((0.0, 0));
                entry.0 += v.iter().map(|x| f64::from(*x)).sum::<f64>();
                entry.1 += v.len();
            }
            self.update_normalizers(&out);
        }
        self.env_steps += (self.cfg.n_steps * n_envs) as u64;
        // Bootstrap value of the observation after the last step.
        let last_values = {
            let critic_in = self.critic_inputs(&out.critic_obs, &out.state, &out.active, n_envs);
            self.denorm_values(self.ac.infer_values(&critic_in, n_envs)?)
        };
        self.last = Some(out);
        self.compute_advantages(&last_values);
        Ok(episode_metrics(episodes))
    }

    /// Stores rewards and flags of step `t`, and the values of truncated final observations.
    fn record_step(&mut self, t: usize, out: &StepOutput, active: &[bool]) -> Result<()> {
        let (n_agents, n_envs) = (self.spec.n_agents(), self.spec.n_envs);
        let mut any_truncated = false;
        for a in 0..n_agents {
            for e in 0..n_envs {
                let (r, i) = (self.buf.row(a, t, e), e * n_agents + a);
                // A dead agent's row is masked out of the loss; its reward is not its own.
                self.buf.rewards[r] = if active[i] { out.rewards[i] } else { 0.0 };
                self.buf.truncated[r] = active[i] && out.truncated[i] && !out.terminated[i];
                self.buf.ends[r] =
                    out.terminated[i] || out.truncated[i] || !active[i] || out.episode_done[e];
                self.buf.final_values[r] = 0.0;
                any_truncated |= self.buf.truncated[r];
            }
        }
        // A time limit is not a failure: GAE bootstraps a truncated row from the value of the
        // observation the episode ended on (the env has already reset that scene).
        if any_truncated {
            let alive = vec![true; n_envs * n_agents];
            let critic_in =
                self.critic_inputs(&out.final_critic_obs, &out.final_state, &alive, n_envs);
            let final_values = self.denorm_values(self.ac.infer_values(&critic_in, n_envs)?);
            for a in 0..n_agents {
                for e in 0..n_envs {
                    let r = self.buf.row(a, t, e);
                    if self.buf.truncated[r] {
                        self.buf.final_values[r] = final_values[a * n_envs + e];
                    }
                }
            }
        }
        Ok(())
    }

    /// GAE over each (agent, env) sequence of the rollout.
    fn compute_advantages(&mut self, last_values: &[f32]) {
        let (n_agents, n_envs, n_steps) =
            (self.spec.n_agents(), self.spec.n_envs, self.cfg.n_steps);
        let (gamma, lambda) = (self.cfg.gamma, self.cfg.gae_lambda);
        for a in 0..n_agents {
            for e in 0..n_envs {
                let rows: Vec<usize> = (0..n_steps).map(|t| self.buf.row(a, t, e)).collect();
                let pick = |v: &[f32]| rows.iter().map(|&r| v[r]).collect::<Vec<f32>>();
                let pick_flags = |v: &[bool]| rows.iter().map(|&r| v[r]).collect::<Vec<bool>>();
                let (rewards, values, final_values) = (
                    pick(&self.buf.rewards),
                    pick(&self.buf.values),
                    pick(&self.buf.final_values),
                );
                let (ends, truncated) =
                    (pick_flags(&self.buf.ends), pick_flags(&self.buf.truncated));
                let inputs = GaeInputs {
                    rewards: &rewards,
                    values: &values,
                    ends: &ends,
                    truncated: &truncated,
                    final_values: &final_values,
                    last_value: last_values[a * n_envs + e],
                };
                let (mut adv, mut ret) = (vec![0.0; n_steps], vec![0.0; n_steps]);
                gae(&inputs, gamma, lambda, &mut adv, &mut ret);
                for (k, &r) in rows.iter().enumerate() {
                    self.buf.advantages[r] = adv[k];
                    self.buf.returns[r] = ret[k];
                }
            }
        }
    }

    /// `n_epochs` passes over the rollout in shuffled mini-batches; the mean of each loss
    /// metric over all mini-batches.
    fn update(&mut self) -> Result<Metrics> {
        let active: Vec<bool> = self.buf.active.clone();
        let mut adv = self.buf.advantages.clone();
        // Advantages are normalized once per rollout over live rows, as rsl_rl does (CleanRL
        // normalizes each mini-batch).
        if self.cfg.normalize_advantages {
            normalize_masked(&mut adv, &active);
        }
        // With value normalization the critic regresses returns normalized by running
        // statistics (MAPPO's ValueNorm).
        if self.cfg.value_normalization {
            self.value_norm
                .stats
                .update(&self.buf.returns, Some(&active));
        }
        let normalize_value = |v: f32| {
            if self.cfg.value_normalization {
                self.value_norm.normalize(v)
            } else {
                v
            }
        };
        let old_values: Vec<f32> = self
            .buf
            .values
            .iter()
            .map(|v| normalize_value(*v))
            .collect();
        let returns: Vec<f32> = self
            .buf
            .returns
            .iter()
            .map(|v| normalize_value(*v))
            .collect();
        let old_log_stds: Vec<Vec<f32>> = (0..self.ac.actors.len())
            .map(|k| self.ac.log_std_values(k))
            .collect::<Result<_>>()?;
        let n_samples = self.buf.samples();
        let batch_size = n_samples.div_ceil(self.cfg.n_minibatches);
        let mut sums: BTreeMap<&'static str, f64> = BTreeMap::new();
        let mut count = 0.0;
        let mut order: Vec<usize> = (0..n_samples).collect();
        for _ in 0..self.cfg.n_epochs {
            order.shuffle(&mut self.rng);
            for chunk in order.chunks(batch_size) {
                // A sample is a (step, env) pair; its rows are every agent's (agent-major).
                let batch = MiniBatch {
                    rows: self.buf.gather_rows(chunk),
                    m: chunk.len(),
                    adv: &adv,
                    old_values: &old_values,
                    returns: &returns,
                    old_log_stds: &old_log_stds,
                };
                for (k, v) in self.minibatch_step(&batch)? {
                    *sums.entry(k).or_insert(0.0) += v;
                }
                count += 1.0;
            }
        }
        let mut m: Metrics = sums
            .into_iter()
            .map(|(k, v)| (k.to_owned(), v / count))
            .collect();
        m.insert(
            "losses/explained_variance".into(),
            explained_variance(&self.buf.values, &self.buf.returns, &active),
        );
        Ok(m)
    }

    /// One gradient step on mini-batch `b`; its loss metrics.
    fn minibatch_step(&mut self, b: &MiniBatch) -> Result<Vec<(&'static str, f64)>> {
        let dev = self.ac.log_stds[0].device().clone();
        let (rows, n_rows) = (&b.rows, b.rows.len());
        let (da, dc, ad) = (self.dims.actor_in, self.dims.critic_in, self.dims.act);
        let column = |v: Vec<f32>| Tensor::from_vec(v, n_rows, &dev);
        let actor_in = Tensor::from_vec(gather(&self.buf.actor_in, da, rows), (n_rows, da), &dev)?;
        let critic_in =
            Tensor::from_vec(gather(&self.buf.critic_in, dc, rows), (n_rows, dc), &dev)?;
        let actions = Tensor::from_vec(gather(&self.buf.actions, ad, rows), (n_rows, ad), &dev)?;
        // Dead agents' rows stay in the batch (fixed shapes) and are masked out of every mean.
        let mask_values: Vec<f32> = rows
            .iter()
            .map(|&i| if self.buf.active[i] { 1.0 } else { 0.0 })
            .collect();
        let means = self.ac.forward_means(&actor_in, b.m)?;
        let mut log_probs = Vec::new();
        let mut entropies = Vec::new();
        for (k, start, len) in self.ac.blocks(b.m) {
            let log_std = self.ac.log_stds[k].as_tensor();
            let (acts, mus) = (actions.narrow(0, start, len)?, means.narrow(0, start, len)?);
            // A narrower agent's padding is not an action dim: it adds nothing to log π.
            let own = self.ac.act_dim_of(k);
            let (acts, mus) = if own == ad {
                (acts, mus)
            } else {
                (acts.narrow(1, 0, own)?, mus.narrow(1, 0, own)?)
            };
            log_probs.push(log_prob(&acts, &mus, log_std)?);
            entropies.push(entropy(log_std)?);
        }
        let log_probs = if log_probs.len() == 1 {
            log_probs.remove(0)
        } else {
            Tensor::cat(&log_probs, 0)?
        };
        let entropy = (Tensor::stack(&entropies, 0)?.sum_all()? / entropies.len() as f64)?;
        // rsl_rl's adaptive schedule reads the KL of the policy before this step.
        let kl = self.mean_kl(b, &means, &mask_values)?;
        if self.cfg.lr_schedule == LrSchedule::Adaptive {
            adapt_lr(&mut self.opt.settings.lr, kl, self.cfg.desired_kl);
        }
        let values = self.ac.forward_values(&critic_in, b.m)?;
        let (old_log_probs, advantages) = (
            column(gather(&self.buf.log_probs, 1, rows))?,
            column(gather(b.adv, 1, rows))?,
        );
        let (old_values, returns) = (
            column(gather(b.old_values, 1, rows))?,
            column(gather(b.returns, 1, rows))?,
        );
        let mask = column(mask_values.clone())?;
        let inputs = LossInputs {
            log_probs: &log_probs,
            old_log_probs: &old_log_probs,
            advantages: &advantages,
            values: &values,
            old_values: &old_values,
            returns: &returns,
            mask: &mask,
            entropy: &entropy,
        };
        let coefs = LossCoefs {
            clip: self.cfg.clip_coef,
            clip_value: self.cfg.clip_value_loss,
            value_coef: self.cfg.value_coef,
            entropy_coef: self.cfg.entropy_coef,
        };
        let loss = ppo_loss(&inputs, coefs)?;
        let total = loss.total.to_scalar::<f32>()?;
        if !total.is_finite() {
            return Err(AlgoError::NonFinite(format!(
                "PPO loss at iteration {}",
                self.iteration
            )));
        }
        let store = loss.total.backward()?;
        let mut grads = collect_grads(&store, self.opt.vars())?;
        let grad_norm = clip_grad_norm(&mut grads, f64::from(self.cfg.max_grad_norm));
        self.opt.apply(&grads)?;
        let (approx_kl, clipfrac) = ratio_stats(
            &loss.ratio.to_vec1::<f32>()?,
            &mask_values,
            self.cfg.clip_coef,
        );
        Ok(vec![
            (
                "losses/policy_loss",
                f64::from(loss.policy.to_scalar::<f32>()?),
            ),
            (
                "losses/value_loss",
                f64::from(loss.value.to_scalar::<f32>()?),
            ),
            ("losses/entropy", f64::from(entropy.to_scalar::<f32>()?)),
            ("losses/approx_kl", approx_kl),
            ("losses/clipfrac", clipfrac),
            ("losses/kl", kl),
            ("losses/grad_norm", grad_norm),
        ])
    }

    /// Mean `KL(old ‖ new)` over the active rows of the mini-batch (the Gaussians' closed
    /// form, per net's std).
    fn mean_kl(&self, b: &MiniBatch, means: &Tensor, mask: &[f32]) -> Result<f64> {
        let act_dim = self.dims.act;
        let new_means = means.flatten_all()?.to_vec1::<f32>()?;
        let new_log_stds: Vec<Vec<f32>> = (0..self.ac.actors.len())
            .map(|k| self.ac.log_std_values(k))
            .collect::<Result<_>>()?;
        let (mut sum, mut n) = (0.0, 0.0);
        for (net, start, len) in self.ac.blocks(b.m) {
            let own = self.ac.act_dim_of(net);
            for i in start..start + len {
                if mask[i] == 0.0 {
                    continue;
                }
                sum += kl_raw(
                    &self.buf.mean(b.rows[i])[..own],
                    &b.old_log_stds[net],
                    &new_means[i * act_dim..i * act_dim + own],
                    &new_log_stds[net],
                );
                n += 1.0;
            }
        }
        Ok(if n > 0.0 { sum / n } else { 0.0 })
    }

    /// Agent-major actor inputs from env-layout policy observations (normalized, plus ids;
    /// each agent's own dims, padded with zeros to the buffer's row).
    fn actor_inputs(&self, obs: &[f32], n_envs: usize) -> Vec<f32> {
        let (n_agents, policy_dim) = (self.spec.n_agents(), self.spec.policy_dim());
        let width = self.dims.actor_in;
        let mut x = Vec::with_capacity(n_agents * n_envs * width);
        for a in 0..n_agents {
            let (own, norm) = (self.own[a].policy, norm_of(&self.obs_norms, a));
            let fixed = norm_of(&self.obs_fixed, a);
            for e in 0..n_envs {
                let start = (e * n_agents + a) * policy_dim;
                let mut row = obs[start..start + own].to_vec();
                if self.cfg.obs_normalization {
                    norm.normalize_with(&mut row, self.cfg.obs_clip, fixed);
                }
                x.extend_from_slice(&row);
                if self.cfg.network.agent_id {
                    x.extend((0..n_agents).map(|k| if k == a { 1.0 } else { 0.0 }));
                }
                x.resize((a * n_envs + e + 1) * width, 0.0);
            }
        }
        x
    }

    /// Agent-major critic inputs from `critic_obs` (local) or `state` (centralized).
    fn critic_inputs(
        &self,
        critic_obs: &[f32],
        state: &[f32],
        active: &[bool],
        n_envs: usize,
    ) -> Vec<f32> {
        let n_agents = self.spec.n_agents();
        let central = self.cfg.network.critic_input == CriticInput::Centralized;
        // A centralized critic sees the same state for every agent: the one-hot id tells
        // whose value it is.
        let with_id = central || self.cfg.network.agent_id;
        let (width, row_width) = (self.dims.critic_in, self.spec.critic_dim());
        let mut x = Vec::with_capacity(n_agents * n_envs * width);
        for a in 0..n_agents {
            let (raw, norm) = (self.own[a].critic, norm_of(&self.critic_norms, a));
            let fixed = norm_of(&self.critic_fixed, a);
            for e in 0..n_envs {
                let alive = active[e * n_agents + a];
                let mut row = if central {
                    if alive {
                        state[e * raw..(e + 1) * raw].to_vec()
                    } else {
                        vec![0.0; raw]
                    }
                } else {
                    let start = (e * n_agents + a) * row_width;
                    critic_obs[start..start + raw].to_vec()
                };
                let dead_central = central && !alive;
                if self.cfg.obs_normalization && !dead_central {
                    norm.normalize_with(&mut row, self.cfg.obs_clip, fixed);
                }
                x.extend_from_slice(&row);
                if with_id {
                    x.extend((0..n_agents).map(|k| if k == a { 1.0 } else { 0.0 }));
                }
                x.resize((a * n_envs + e + 1) * width, 0.0);
            }
        }
        x
    }

    /// Running observation statistics over live agents (the centralized state has no dead
    /// rows: it is one per env). Agents that differ keep their own, over their own dims.
    fn update_normalizers(&mut self, out: &StepOutput) {
        if !self.cfg.obs_normalization {
            return;
        }
        let policy_dim = self.spec.policy_dim();
        update_rows(
            &mut self.obs_norms,
            &out.policy_obs,
            policy_dim,
            &out.active,
        );
        match self.cfg.network.critic_input {
            CriticInput::Local => {
                let critic_dim = self.spec.critic_dim();
                update_rows(
                    &mut self.critic_norms,
                    &out.critic_obs,
                    critic_dim,
                    &out.active,
                );
            }
            CriticInput::Centralized => self.critic_norms[0].update(&out.state, None),
        }
    }

    /// Agent-major `[A·E, act]` rows in the env's `[E, A, act]` layout.
    fn to_env_layout(&self, agent_major: &[f32], n_envs: usize) -> Vec<f32> {
        let (n_agents, width) = (self.spec.n_agents(), self.dims.act);
        let mut out = vec![0.0; agent_major.len()];
        for a in 0..n_agents {
            for e in 0..n_envs {
                let src = (a * n_envs + e) * width;
                let dst = (e * n_agents + a) * width;
                out[dst..dst + width].copy_from_slice(&agent_major[src..src + width]);
            }
        }
        out
    }

    /// Critic outputs in return units (the critic predicts normalized returns).
    fn denorm_values(&self, mut v: Vec<f32>) -> Vec<f32> {
        if self.cfg.value_normalization {
            v.iter_mut()
                .for_each(|x| *x = self.value_norm.denormalize(*x));
        }
        v
    }

    /// The configuration.
    pub fn config(&self) -> &PpoConfig {
        &self.cfg
    }
    /// The networks.
    pub fn actor_critic(&self) -> &ActorCritic {
        &self.ac
    }
    /// Completed iterations.
    pub fn iteration(&self) -> u64 {
        self.iteration
    }
    /// Env transitions collected (per env step, not per agent).
    pub fn env_steps(&self) -> u64 {
        self.env_steps
    }
    /// Current learning rate.
    pub fn learning_rate(&self) -> f64 {
        self.opt.settings.lr
    }
    /// Policy-observation normalizer statistics (agent 0's when the agents' spaces differ; see
    /// [`Ppo::obs_normalizers`]).
    pub fn obs_normalizer(&self) -> &RunningMeanStd {
        &self.obs_norms[0]
    }
    /// Policy-observation normalizers: one shared by all agents, or one per agent (over its
    /// own dims) when their spaces differ.
    pub fn obs_normalizers(&self) -> &[RunningMeanStd] {
        &self.obs_norms
    }

    /// Deterministic action means for env-layout observations `[n_envs, n_agents, policy_dim]`
    /// (evaluation; normalizers are not updated). Returns `[n_envs, n_agents, act_dim]`, zeros
    /// in the padding of narrower agents.
    pub fn act_deterministic(&self, policy_obs: &[f32]) -> Result<Vec<f32>> {
        let n_envs = policy_obs.len() / (self.spec.n_agents() * self.spec.policy_dim()).max(1);
        let x = self.actor_inputs(policy_obs, n_envs);
        let means = self.ac.infer_means(&x, n_envs)?;
        Ok(self.to_env_layout(&means, n_envs))
    }

    /// Re-evaluates the current actor on the last rollout's stored inputs and actions:
    /// `(max |log π(a) − stored log-prob|, mean KL(stored ‖ current))` over active rows.
    /// Both are ~0 right after a rollout (or after an update with a negligible step): the
    /// update then sees exactly the policy that acted (same inputs, rows and std).
    pub fn replay_rollout(&self) -> Result<(f64, f64)> {
        let (act_dim, per_agent) = (self.dims.act, self.buf.samples());
        let means = self.ac.infer_means(&self.buf.actor_in, per_agent)?;
        let (mut max_dlp, mut kl, mut n) = (0.0_f64, 0.0, 0.0);
        for a in 0..self.spec.n_agents() {
            let log_std = self.ac.log_std_values(self.ac.net_of(a))?;
            let own = self.own[a].act;
            for r in a * per_agent..(a + 1) * per_agent {
                if !self.buf.active[r] {
                    continue;
                }
                let new = &means[r * act_dim..r * act_dim + own];
                let lp = log_prob_raw(&self.buf.action(r)[..own], new, &log_std);
                max_dlp = max_dlp.max(f64::from(lp - self.buf.log_probs[r]).abs());
                kl += kl_raw(&self.buf.mean(r)[..own], &log_std, new, &log_std);
                n += 1.0;
            }
        }
        Ok((max_dlp, if n > 0.0 { kl / n } else { 0.0 }))
    }
}

/// One mini-batch: its buffer rows (agent-major blocks of `m` samples each) and the
/// rollout-wide columns it reads.
struct MiniBatch<'a> {
    rows: Vec<usize>,
    m: usize,
    adv: &'a [f32],
    old_values: &'a [f32],
    returns: &'a [f32],
    old_log_stds: &'a [Vec<f32>],
}

/// rsl_rl's adaptive learning-rate rule.
pub fn adapt_lr(lr: &mut f64, kl: f64, desired: f64) {
    if kl > 2.0 * desired {
        *lr = (*lr / 1.5).max(1e-5);
    } else if kl < desired / 2.0 && kl > 0.0 {
        *lr = (*lr * 1.5).min(1e-2);
    }
}

/// `(approx_kl, clipfrac)`: CleanRL's `mean((r − 1) − log r)` and `mean(|r − 1| > ε)` over active rows.
fn ratio_stats(ratio: &[f32], mask: &[f32], clip: f32) -> (f64, f64) {
    let (mut kl, mut cf, mut n) = (0.0, 0.0, 0.0);
    for (r, m) in ratio.iter().zip(mask) {
        if *m > 0.0 {
            let r = f64::from(*r);
            kl += (r - 1.0) - r.ln();
            cf += if (r - 1.0).abs() > f64::from(clip) {
                1.0
            } else {
                0.0
            };
            n += 1.0;
        }
    }
    let n: f64 = if n > 0.0 { n } else { 1.0 };
    (kl / n, cf / n)
}

/// `(x − mean) / (std + 1e-8)` over the masked entries (in place; others untouched).
pub fn normalize_masked(x: &mut [f32], mask: &[bool]) {
    let vals: Vec<f64> = x
        .iter()
        .zip(mask)
        .filter(|(_, m)| **m)
        .map(|(v, _)| f64::from(*v))
        .collect();
    if vals.len() < 2 {
        return;
    }
    let mean = vals.iter().sum::<f64>() / vals.len() as f64;
    let var = vals.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (vals.len() - 1) as f64;
    let std = var.sqrt() + 1e-8;
    x.iter_mut()
        .zip(mask)
        .filter(|(_, m)| **m)
        .for_each(|(v, _)| *v = ((f64::from(*v) - mean) / std) as f32);
}

/// `1 − Var(R − V) / Var(R)` over active rows (NaN when the returns have no variance).
pub fn explained_variance(values: &[f32], returns: &[f32], mask: &[bool]) -> f64 {
    let pairs: Vec<(f64, f64)> = values
        .iter()
        .zip(returns)
        .zip(mask)
        .filter(|(_, m)| **m)
        .map(|((v, r), _)| (f64::from(*v), f64::from(*r)))
        .collect();
    let n = pairs.len() as f64;
    let var = |xs: &mut dyn Iterator<Item = f64>| {
        let v: Vec<f64> = xs.collect();
        let m = v.iter().sum::<f64>() / n;
        v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n
    };
    let var_r = var(&mut pairs.iter().map(|p| p.1));
    let var_e = var(&mut pairs.iter().map(|p| p.1 - p.0));
    if var_r == 0.0 {
        f64::NAN
    } else {
        1.0 - var_e / var_r
    }
}

fn episode_metrics(ep: BTreeMap<String, (f64, usize)>) -> Metrics {
    let mut m = Metrics::new();
    for (k, (sum, n)) in ep {
        if n == 0 {
            continue;
        }
        let mean = sum / n as f64;
        match k.as_str() {
            INFO_RETURN => m.insert("charts/episodic_return".into(), mean),
            INFO_RETURN_UNSCALED => m.insert("charts/episodic_return_unscaled".into(), mean),
            INFO_LENGTH => m.insert("charts/episodic_length".into(), mean),
            other => m.insert(format!("env/{other}"), mean),
        };
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::distributions::HALF_LOG_2PI;
    use crate::testenvs::hetero::VecHeteroRendezvous;

    /// The rollout of agents of different widths: each net reads its agent's first dims, and a
    /// stored log-probability is the Gaussian density over the agent's own action dims only.
    #[test]
    fn stored_rows_of_narrower_agents_cover_their_own_dims() -> Result<()> {
        let cfg = PpoConfig {
            n_steps: 4,
            network: crate::config::NetworkConfig {
                actor_hidden: vec![8],
                critic_hidden: vec![8],
                agent_id: true,
                init_std: 0.7,
                ..Default::default()
            },
            ..PpoConfig::default()
        };
        let mut env = VecHeteroRendezvous::new(3);
        let mut ppo = Ppo::new(cfg, env.spec(), &Device::Cpu)?;
        ppo.collect(&mut env)?;
        let b = &ppo.buf;
        // Row widths (ids included): actor 6 + 2, critic 7 + 2, action 3. Agent 0's own
        // widths: actor 8, critic 8, action 2; agent 1's: 7, 9, 3.
        assert_eq!((b.actor_dim, b.critic_dim, b.act_dim), (8, 9, 3));
        for (agent, (own_in, own_critic, own_act)) in [(8, 8, 2), (7, 9, 3)].into_iter().enumerate()
        {
            let log_std = ppo.ac.log_std_values(agent)?;
            assert_eq!(log_std.len(), own_act);
            for t in 0..4 {
                for e in 0..3 {
                    let r = b.row(agent, t, e);
                    let x = &b.actor_in[r * 8..(r + 1) * 8];
                    assert!(x[own_in..].iter().all(|v| *v == 0.0), "{x:?}");
                    assert_eq!(&x[own_in - 2..own_in], [[1.0, 0.0], [0.0, 1.0]][agent]);
                    let c = &b.critic_in[r * 9..(r + 1) * 9];
                    assert!(c[own_critic..].iter().all(|v| *v == 0.0), "{c:?}");
                    let value = ppo.ac.critics[agent].infer(&c[..own_critic], 1)?[0];
                    assert_eq!(b.values[r], ppo.denorm_values(vec![value])[0]);
                    // The agent's actor on its own inputs gives the stored mean.
                    let mean = ppo.ac.actors[agent].infer(&x[..own_in], 1)?;
                    assert_eq!(&b.mean(r)[..own_act], &mean[..]);
                    let (action, mu) = (b.action(r), b.mean(r));
                    assert!(
                        action[own_act..]
                            .iter()
                            .chain(&mu[own_act..])
                            .all(|v| *v == 0.0)
                    );
                    let mut want = 0.0_f64;
                    for i in 0..own_act {
                        let sigma = f64::from(log_std[i]).exp();
                        let z = (f64::from(action[i]) - f64::from(mu[i])) / sigma;
                        want += -0.5 * z * z - f64::from(log_std[i]) - HALF_LOG_2PI;
                    }
                    let got = f64::from(b.log_probs[r]);
                    assert!((got - want).abs() < 1e-5, "agent {agent}: {got} vs {want}");
                }
            }
        }
        Ok(())
    }

    /// With `bounded_obs: bounds` a feature with finite bounds reaches the nets as its
    /// position in them, `[low, high]` → `[−1, 1]`, whatever its running statistics; the
    /// unbounded one keeps them. With the default both use the statistics (and a rare 0/1
    /// feature hits the clip). Numbers by hand.
    #[test]
    fn bounded_features_are_scaled_by_their_bounds() -> Result<()> {
        let space = BoxSpace::new(
            vec![0.0, f32::NEG_INFINITY],
            vec![1.0, f32::INFINITY],
            vec![2],
        )
        .expect("box");
        let agent = AgentSpaces {
            action: BoxSpace::unbounded(1),
            policy_obs: space.clone(),
            critic_obs: space.clone(),
        };
        let spec = EnvSpec::new(1, vec![agent; 2], BoxSpace::unbounded(0), vec![]);
        let inputs = |bounded_obs| -> Result<(Vec<f32>, Vec<f32>)> {
            let cfg = PpoConfig {
                bounded_obs,
                network: crate::config::NetworkConfig {
                    actor_hidden: vec![4],
                    critic_hidden: vec![4],
                    ..Default::default()
                },
                ..PpoConfig::default()
            };
            let mut ppo = Ppo::new(cfg, &spec, &Device::Cpu)?;
            // A mask set in 1 % of the steps (mean 0.01, variance 0.0099) and a feature of
            // mean 2 and variance 4.
            for norm in ppo.obs_norms.iter_mut().chain(ppo.critic_norms.iter_mut()) {
                norm.mean = vec![0.01, 2.0];
                norm.var = vec![0.0099, 4.0];
                norm.count = 100.0;
            }
            let obs = [1.0, 4.0, 0.0, 4.0];
            Ok((
                ppo.actor_inputs(&obs, 1),
                ppo.critic_inputs(&obs, &[], &[true, true], 1),
            ))
        };
        let (actor, critic) = inputs(Some(BoundedObs::Bounds))?;
        assert_eq!(actor, [1.0, 1.0, -1.0, 1.0]);
        assert_eq!(critic, actor);
        for running in [None, Some(BoundedObs::Running)] {
            let (actor, critic) = inputs(running)?;
            // (1 − 0.01) / √0.0099 = 9.95; (0 − 0.01) / √0.0099 = −0.1005.
            let want = [9.9499, 1.0, -0.1005, 1.0];
            assert!(
                actor.iter().zip(want).all(|(a, w)| (a - w).abs() < 1e-3),
                "{actor:?}"
            );
            assert_eq!(critic, actor);
        }
        Ok(())
    }

    #[test]
    fn adaptive_rule_and_masked_stats() {
        let mut lr = 1e-3;
        adapt_lr(&mut lr, 0.05, 0.01);
        assert!((lr - 1e-3 / 1.5).abs() < 1e-15);
        adapt_lr(&mut lr, 0.001, 0.01);
        assert!((lr - 1e-3).abs() < 1e-15);
        adapt_lr(&mut lr, 0.0, 0.01);
        assert!((lr - 1e-3).abs() < 1e-15);
        let mut x = vec![1.0, 3.0, 100.0];
        normalize_masked(&mut x, &[true, true, false]);
        assert!(
            (x[0] + std::f32::consts::FRAC_1_SQRT_2).abs() < 1e-5
                && (x[1] - std::f32::consts::FRAC_1_SQRT_2).abs() < 1e-5
                && x[2] == 100.0
        );
        let ev = explained_variance(&[1.0, 2.0], &[1.0, 2.0], &[true, true]);
        assert!((ev - 1.0).abs() < 1e-12);
        assert!(explained_variance(&[0.0, 0.0], &[1.0, 3.0], &[true, true]).abs() < 1e-12);
        let (kl, cf) = ratio_stats(&[1.0, 1.5], &[1.0, 1.0], 0.2);
        assert!((kl - (0.5 - 1.5_f64.ln()) / 2.0).abs() < 1e-7 && (cf - 0.5).abs() < 1e-12);
    }
}
