//! PPO / MAPPO: rollout → GAE → epochs of mini-batch updates → metrics.
//!
//! MAPPO is this PPO with `network.critic_input = centralized` (critic on the global state plus
//! the agent id, zero state for dead agents) and usually `share_parameters = true`.

use std::collections::BTreeMap;

use candle_core::{Device, Tensor};
use interplay_core::env::{
    EnvSpec, INFO_LENGTH, INFO_RETURN, INFO_RETURN_UNSCALED, StepOutput, VecMultiAgentEnv,
};
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

use crate::buffer::{RolloutBuffer, gather};
use crate::config::{CriticInput, LrSchedule, PpoConfig};
use crate::distributions::{entropy, kl_raw, log_prob, log_prob_raw, sample_raw};
use crate::error::{AlgoError, Result};
use crate::gae::{GaeInputs, gae};
use crate::loss::{LossCoefs, LossInputs, ppo_loss};
use crate::normalizer::{RunningMeanStd, ValueNorm};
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
    pub(crate) obs_norm: RunningMeanStd,
    pub(crate) critic_norm: RunningMeanStd,
    pub(crate) value_norm: ValueNorm,
    pub(crate) rng: ChaCha8Rng,
    pub(crate) iteration: u64,
    pub(crate) env_steps: u64,
    pub(crate) last: Option<StepOutput>,
    dims: NetDims,
    buf: RolloutBuffer,
}

impl Ppo {
    /// A fresh learner for envs shaped like `spec`.
    pub fn new(cfg: PpoConfig, spec: &EnvSpec, device: &Device) -> Result<Self> {
        cfg.validate()?;
        let n_agents = spec.n_agents();
        if n_agents == 0 || spec.n_envs == 0 {
            return Err(AlgoError::Mismatch("env has no agents or no envs".into()));
        }
        let critic_raw = match cfg.network.critic_input {
            CriticInput::Local => spec.critic_dim(),
            CriticInput::Centralized => spec.state_dim(),
        };
        let dims = NetDims::new(
            &cfg.network,
            n_agents,
            spec.policy_dim(),
            critic_raw,
            spec.act_dim(),
        );
        let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
        let ac = ActorCritic::new(&cfg.network, n_agents, dims, &mut rng, device)?;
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
            obs_norm: RunningMeanStd::new(spec.policy_dim()),
            critic_norm: RunningMeanStd::new(critic_raw),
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
            buf,
        })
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
        self.opt.lr
    }
    /// Policy-observation normalizer statistics.
    pub fn obs_normalizer(&self) -> &RunningMeanStd {
        &self.obs_norm
    }

    /// Deterministic action means for env-layout observations `[n_envs, n_agents, policy_dim]`
    /// (evaluation; normalizers are not updated). Returns `[n_envs, n_agents, act_dim]`.
    pub fn act_deterministic(&self, policy_obs: &[f32]) -> Result<Vec<f32>> {
        let n_envs = policy_obs.len() / (self.spec.n_agents() * self.spec.policy_dim()).max(1);
        let x = self.actor_inputs(policy_obs, n_envs, false);
        let means = self.ac.infer_means(&x, n_envs)?;
        Ok(self.to_env_layout(&means, n_envs))
    }

    /// Re-evaluates the current actor on the last rollout's stored inputs and actions:
    /// `(max |log π(a) − stored log-prob|, mean KL(stored ‖ current))` over active rows.
    /// Both are ~0 right after a rollout (or after an update with a negligible step): the
    /// update then sees exactly the policy that acted (same inputs, rows and std).
    pub fn replay_rollout(&self) -> Result<(f64, f64)> {
        let (ad, m) = (self.dims.act, self.buf.samples());
        let means = self.ac.infer_means(&self.buf.actor_in, m)?;
        let (mut max_dlp, mut kl, mut n) = (0.0_f64, 0.0, 0.0);
        for a in 0..self.spec.n_agents() {
            let ls = self
                .ac
                .log_std_values(if self.ac.actors.len() == 1 { 0 } else { a })?;
            for r in a * m..(a + 1) * m {
                if !self.buf.active[r] {
                    continue;
                }
                let (old, new) = (
                    &self.buf.means[r * ad..(r + 1) * ad],
                    &means[r * ad..(r + 1) * ad],
                );
                let lp = log_prob_raw(&self.buf.actions[r * ad..(r + 1) * ad], new, &ls);
                max_dlp = max_dlp.max(f64::from(lp - self.buf.log_probs[r]).abs());
                kl += kl_raw(old, &ls, new, &ls);
                n += 1.0;
            }
        }
        Ok((max_dlp, if n > 0.0 { kl / n } else { 0.0 }))
    }

    /// Agent-major actor inputs from env-layout policy observations (normalized, plus ids).
    fn actor_inputs(&self, obs: &[f32], n_envs: usize, _update: bool) -> Vec<f32> {
        let (na, pd) = (self.spec.n_agents(), self.spec.policy_dim());
        let mut x = Vec::with_capacity(na * n_envs * self.dims.actor_in);
        for a in 0..na {
            for e in 0..n_envs {
                let start = (e * na + a) * pd;
                let mut row = obs[start..start + pd].to_vec();
                if self.cfg.obs_normalization {
                    self.obs_norm.normalize(&mut row, self.cfg.obs_clip);
                }
                x.extend_from_slice(&row);
                if self.cfg.network.agent_id {
                    x.extend((0..na).map(|k| if k == a { 1.0 } else { 0.0 }));
                }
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
        let na = self.spec.n_agents();
        let central = self.cfg.network.critic_input == CriticInput::Centralized;
        let with_id = central || self.cfg.network.agent_id;
        let raw = self.critic_norm.dim();
        let mut x = Vec::with_capacity(na * n_envs * self.dims.critic_in);
        for a in 0..na {
            for e in 0..n_envs {
                let mut row = if central {
                    if active[e * na + a] {
                        state[e * raw..(e + 1) * raw].to_vec()
                    } else {
                        vec![0.0; raw]
                    }
                } else {
                    critic_obs[(e * na + a) * raw..(e * na + a + 1) * raw].to_vec()
                };
                let dead_central = central && !active[e * na + a];
                if self.cfg.obs_normalization && !dead_central {
                    self.critic_norm.normalize(&mut row, self.cfg.obs_clip);
                }
                x.extend_from_slice(&row);
                if with_id {
                    x.extend((0..na).map(|k| if k == a { 1.0 } else { 0.0 }));
                }
            }
        }
        x
    }

    fn update_normalizers(&mut self, out: &StepOutput) {
        if !self.cfg.obs_normalization {
            return;
        }
        self.obs_norm.update(&out.policy_obs, Some(&out.active));
        match self.cfg.network.critic_input {
            CriticInput::Local => self.critic_norm.update(&out.critic_obs, Some(&out.active)),
            CriticInput::Centralized => self.critic_norm.update(&out.state, None),
        }
    }

    fn to_env_layout(&self, agent_major: &[f32], n_envs: usize) -> Vec<f32> {
        let (na, w) = (self.spec.n_agents(), self.dims.act);
        let mut out = vec![0.0; agent_major.len()];
        for a in 0..na {
            for e in 0..n_envs {
                let src = (a * n_envs + e) * w;
                let dst = (e * na + a) * w;
                out[dst..dst + w].copy_from_slice(&agent_major[src..src + w]);
            }
        }
        out
    }

    fn denorm_values(&self, mut v: Vec<f32>) -> Vec<f32> {
        if self.cfg.value_normalization {
            v.iter_mut()
                .for_each(|x| *x = self.value_norm.denormalize(*x));
        }
        v
    }

    /// Collects `n_steps` transitions from every env into the buffer; returns episode stats.
    fn collect(&mut self, env: &mut dyn VecMultiAgentEnv) -> Result<Metrics> {
        let (na, ne, t_len, ad) = (
            self.spec.n_agents(),
            self.spec.n_envs,
            self.cfg.n_steps,
            self.dims.act,
        );
        let mut out = match self.last.take() {
            Some(o) => o,
            None => {
                let mut o = StepOutput::new(&self.spec);
                env.reset(self.cfg.seed, &mut o)?;
                self.update_normalizers(&o);
                o
            }
        };
        let log_stds: Vec<Vec<f32>> = (0..self.ac.actors.len())
            .map(|k| self.ac.log_std_values(k))
            .collect::<Result<_>>()?;
        let mut episodes: BTreeMap<String, (f64, usize)> = BTreeMap::new();
        let mut env_actions = vec![0.0_f32; ne * na * ad];
        for t in 0..t_len {
            let active = out.active.clone();
            let xa = self.actor_inputs(&out.policy_obs, ne, true);
            let xc = self.critic_inputs(&out.critic_obs, &out.state, &active, ne);
            let means = self.ac.infer_means(&xa, ne)?;
            let values = self.denorm_values(self.ac.infer_values(&xc, ne)?);
            for a in 0..na {
                let ls = &log_stds[if log_stds.len() == 1 { 0 } else { a }];
                for e in 0..ne {
                    let (r, src) = (self.buf.row(a, t, e), a * ne + e);
                    let mean = &means[src * ad..(src + 1) * ad];
                    let act = &mut self.buf.actions[r * ad..(r + 1) * ad];
                    sample_raw(mean, ls, &mut self.rng, act);
                    self.buf.log_probs[r] = log_prob_raw(act, mean, ls);
                    self.buf.means[r * ad..(r + 1) * ad].copy_from_slice(mean);
                    self.buf.values[r] = values[src];
                    self.buf.active[r] = active[e * na + a];
                    let dst = (e * na + a) * ad;
                    env_actions[dst..dst + ad].copy_from_slice(act);
                    let (da, dc) = (self.dims.actor_in, self.dims.critic_in);
                    self.buf.actor_in[r * da..(r + 1) * da]
                        .copy_from_slice(&xa[src * da..(src + 1) * da]);
                    self.buf.critic_in[r * dc..(r + 1) * dc]
                        .copy_from_slice(&xc[src * dc..(src + 1) * dc]);
                }
            }
            self.spec.action_space.clip_batch(&mut env_actions);
            env.step(&env_actions, &mut out)?;
            self.record_step(t, &out, &active)?;
            for (k, v) in out.episode_info.iter() {
                let entry = episodes.entry(k.to_owned()).or_insert((0.0, 0));
                entry.0 += v.iter().map(|x| f64::from(*x)).sum::<f64>();
                entry.1 += v.len();
            }
            self.update_normalizers(&out);
        }
        self.env_steps += (t_len * ne) as u64;
        let last_values = {
            let xc = self.critic_inputs(&out.critic_obs, &out.state, &out.active, ne);
            self.denorm_values(self.ac.infer_values(&xc, ne)?)
        };
        self.last = Some(out);
        self.compute_advantages(&last_values);
        Ok(episode_metrics(episodes))
    }

    /// Stores rewards and flags of step `t`, and the values of truncated final observations.
    fn record_step(&mut self, t: usize, out: &StepOutput, active: &[bool]) -> Result<()> {
        let (na, ne) = (self.spec.n_agents(), self.spec.n_envs);
        let mut any_trunc = false;
        for a in 0..na {
            for e in 0..ne {
                let (r, i) = (self.buf.row(a, t, e), e * na + a);
                self.buf.rewards[r] = if active[i] { out.rewards[i] } else { 0.0 };
                self.buf.truncated[r] = active[i] && out.truncated[i] && !out.terminated[i];
                self.buf.ends[r] =
                    out.terminated[i] || out.truncated[i] || !active[i] || out.episode_done[e];
                self.buf.final_values[r] = 0.0;
                any_trunc |= self.buf.truncated[r];
            }
        }
        if any_trunc {
            let alive = vec![true; ne * na];
            let xc = self.critic_inputs(&out.final_critic_obs, &out.final_state, &alive, ne);
            let fv = self.denorm_values(self.ac.infer_values(&xc, ne)?);
            for a in 0..na {
                for e in 0..ne {
                    let r = self.buf.row(a, t, e);
                    if self.buf.truncated[r] {
                        self.buf.final_values[r] = fv[a * ne + e];
                    }
                }
            }
        }
        Ok(())
    }

    fn compute_advantages(&mut self, last_values: &[f32]) {
        let (na, ne, t_len) = (self.spec.n_agents(), self.spec.n_envs, self.cfg.n_steps);
        let (g, l) = (self.cfg.gamma, self.cfg.gae_lambda);
        for a in 0..na {
            for e in 0..ne {
                let rows: Vec<usize> = (0..t_len).map(|t| self.buf.row(a, t, e)).collect();
                let pick = |v: &[f32]| rows.iter().map(|&r| v[r]).collect::<Vec<f32>>();
                let pickb = |v: &[bool]| rows.iter().map(|&r| v[r]).collect::<Vec<bool>>();
                let (rew, val, fin) = (
                    pick(&self.buf.rewards),
                    pick(&self.buf.values),
                    pick(&self.buf.final_values),
                );
                let (ends, trunc) = (pickb(&self.buf.ends), pickb(&self.buf.truncated));
                let inp = GaeInputs {
                    rewards: &rew,
                    values: &val,
                    ends: &ends,
                    truncated: &trunc,
                    final_values: &fin,
                    last_value: last_values[a * ne + e],
                };
                let (mut adv, mut ret) = (vec![0.0; t_len], vec![0.0; t_len]);
                gae(&inp, g, l, &mut adv, &mut ret);
                for (k, &r) in rows.iter().enumerate() {
                    self.buf.advantages[r] = adv[k];
                    self.buf.returns[r] = ret[k];
                }
            }
        }
    }

    /// One PPO iteration: rollout, advantages, `n_epochs × n_minibatches` updates.
    pub fn train_iteration(&mut self, env: &mut dyn VecMultiAgentEnv) -> Result<Metrics> {
        if self.cfg.lr_schedule == LrSchedule::Linear {
            let frac = 1.0 - self.iteration as f64 / self.cfg.anneal_iterations.max(1) as f64;
            self.opt.lr = self.cfg.learning_rate * frac.max(0.0);
        }
        let start = std::time::Instant::now();
        let mut metrics = self.collect(env)?;
        let sps =
            (self.cfg.n_steps * self.spec.n_envs) as f64 / start.elapsed().as_secs_f64().max(1e-9);
        metrics.extend(self.update()?);
        metrics.insert("charts/SPS".into(), sps);
        metrics.insert("charts/learning_rate".into(), self.opt.lr);
        metrics.insert("charts/global_step".into(), self.env_steps as f64);
        self.iteration += 1;
        Ok(metrics)
    }

    fn update(&mut self) -> Result<Metrics> {
        let active: Vec<bool> = self.buf.active.clone();
        let mut adv = self.buf.advantages.clone();
        if self.cfg.normalize_advantages {
            normalize_masked(&mut adv, &active);
        }
        if self.cfg.value_normalization {
            self.value_norm
                .stats
                .update(&self.buf.returns, Some(&active));
        }
        let vn = |v: f32| {
            if self.cfg.value_normalization {
                self.value_norm.normalize(v)
            } else {
                v
            }
        };
        let old_values: Vec<f32> = self.buf.values.iter().map(|v| vn(*v)).collect();
        let returns: Vec<f32> = self.buf.returns.iter().map(|v| vn(*v)).collect();
        let old_ls: Vec<Vec<f32>> = (0..self.ac.actors.len())
            .map(|k| self.ac.log_std_values(k))
            .collect::<Result<_>>()?;
        let n = self.buf.samples();
        let mb = n.div_ceil(self.cfg.n_minibatches);
        let mut sums: BTreeMap<&'static str, f64> = BTreeMap::new();
        let mut count = 0.0;
        let mut order: Vec<usize> = (0..n).collect();
        for _ in 0..self.cfg.n_epochs {
            order.shuffle(&mut self.rng);
            for chunk in order.chunks(mb) {
                let batch = MiniBatch {
                    rows: self.buf.gather_rows(chunk),
                    m: chunk.len(),
                    adv: &adv,
                    old_values: &old_values,
                    returns: &returns,
                    old_ls: &old_ls,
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

    fn minibatch_step(&mut self, b: &MiniBatch) -> Result<Vec<(&'static str, f64)>> {
        let dev = self.ac.log_stds[0].device().clone();
        let (rows, r) = (&b.rows, b.rows.len());
        let (da, dc, ad) = (self.dims.actor_in, self.dims.critic_in, self.dims.act);
        let t1 = |v: Vec<f32>| Tensor::from_vec(v, r, &dev);
        let xa = Tensor::from_vec(gather(&self.buf.actor_in, da, rows), (r, da), &dev)?;
        let xc = Tensor::from_vec(gather(&self.buf.critic_in, dc, rows), (r, dc), &dev)?;
        let actions = Tensor::from_vec(gather(&self.buf.actions, ad, rows), (r, ad), &dev)?;
        let mask_v: Vec<f32> = rows
            .iter()
            .map(|&i| if self.buf.active[i] { 1.0 } else { 0.0 })
            .collect();
        let means = self.ac.forward_means(&xa, b.m)?;
        let mut lps = Vec::new();
        let mut ents = Vec::new();
        for (k, start, len) in self.ac.blocks(b.m) {
            let ls = self.ac.log_stds[k].as_tensor();
            lps.push(log_prob(
                &actions.narrow(0, start, len)?,
                &means.narrow(0, start, len)?,
                ls,
            )?);
            ents.push(entropy(ls)?);
        }
        let log_probs = if lps.len() == 1 {
            lps.remove(0)
        } else {
            Tensor::cat(&lps, 0)?
        };
        let ent = (Tensor::stack(&ents, 0)?.sum_all()? / ents.len() as f64)?;
        let kl = self.mean_kl(b, &means, &mask_v)?;
        if self.cfg.lr_schedule == LrSchedule::Adaptive {
            adapt_lr(&mut self.opt.lr, kl, self.cfg.desired_kl);
        }
        let values = self.ac.forward_values(&xc, b.m)?;
        let (old_lp, adv) = (
            t1(gather(&self.buf.log_probs, 1, rows))?,
            t1(gather(b.adv, 1, rows))?,
        );
        let (old_v, ret) = (
            t1(gather(b.old_values, 1, rows))?,
            t1(gather(b.returns, 1, rows))?,
        );
        let mask = t1(mask_v.clone())?;
        let inp = LossInputs {
            log_probs: &log_probs,
            old_log_probs: &old_lp,
            advantages: &adv,
            values: &values,
            old_values: &old_v,
            returns: &ret,
            mask: &mask,
            entropy: &ent,
        };
        let coefs = LossCoefs {
            clip: self.cfg.clip_coef,
            clip_value: self.cfg.clip_value_loss,
            value_coef: self.cfg.value_coef,
            entropy_coef: self.cfg.entropy_coef,
        };
        let loss = ppo_loss(&inp, coefs)?;
        let total = loss.total.to_scalar::<f32>()?;
        if !total.is_finite() {
            return Err(AlgoError::NonFinite(format!(
                "PPO loss at iteration {}",
                self.iteration
            )));
        }
        let store = loss.total.backward()?;
        let mut grads = collect_grads(&store, self.opt.vars())?;
        let gnorm = clip_grad_norm(&mut grads, f64::from(self.cfg.max_grad_norm));
        self.opt.apply(&grads)?;
        let (approx_kl, clipfrac) =
            ratio_stats(&loss.ratio.to_vec1::<f32>()?, &mask_v, self.cfg.clip_coef);
        Ok(vec![
            (
                "losses/policy_loss",
                f64::from(loss.policy.to_scalar::<f32>()?),
            ),
            (
                "losses/value_loss",
                f64::from(loss.value.to_scalar::<f32>()?),
            ),
            ("losses/entropy", f64::from(ent.to_scalar::<f32>()?)),
            ("losses/approx_kl", approx_kl),
            ("losses/clipfrac", clipfrac),
            ("losses/kl", kl),
            ("losses/grad_norm", gnorm),
        ])
    }

    /// Mean `KL(old ‖ new)` over the active rows of the mini-batch.
    fn mean_kl(&self, b: &MiniBatch, means: &Tensor, mask: &[f32]) -> Result<f64> {
        let ad = self.dims.act;
        let new_means = means.flatten_all()?.to_vec1::<f32>()?;
        let new_ls: Vec<Vec<f32>> = (0..self.ac.actors.len())
            .map(|k| self.ac.log_std_values(k))
            .collect::<Result<_>>()?;
        let (mut s, mut n) = (0.0, 0.0);
        for (k, start, len) in self.ac.blocks(b.m) {
            for i in start..start + len {
                if mask[i] == 0.0 {
                    continue;
                }
                let row = b.rows[i];
                let agent_net = if self.ac.actors.len() == 1 { 0 } else { k };
                let old = &self.buf.means[row * ad..(row + 1) * ad];
                s += kl_raw(
                    old,
                    &b.old_ls[agent_net],
                    &new_means[i * ad..(i + 1) * ad],
                    &new_ls[agent_net],
                );
                n += 1.0;
            }
        }
        Ok(if n > 0.0 { s / n } else { 0.0 })
    }
}

struct MiniBatch<'a> {
    rows: Vec<usize>,
    m: usize,
    adv: &'a [f32],
    old_values: &'a [f32],
    returns: &'a [f32],
    old_ls: &'a [Vec<f32>],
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
