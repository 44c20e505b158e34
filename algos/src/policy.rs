//! Actor-critic networks for `n_agents` agents: shared or per-agent parameters.
//!
//! Batches are **agent-major**: rows `[k·m, (k+1)·m)` belong to agent `k`. With parameter sharing
//! one actor / one critic runs over all rows; otherwise net `k` runs on agent `k`'s block.
//! The actor is a Gaussian MLP with a state-independent log-std parameter `[act_dim]` per actor.
//!
//! Per-agent nets may have different widths ([`ActorCritic::per_agent`], agents whose spaces
//! differ). Batch rows then have the widest net's width: net `k` reads the first
//! `input_dim` entries of its rows, and its outputs are padded with zeros to the widest output.

use candle_core::{Device, Tensor, Var};
use rand::Rng;

use crate::config::{CriticInput, NetworkConfig};
use crate::error::Result;
use crate::mlp::Mlp;

/// Gaussian actors and value critics.
#[derive(Debug, Clone)]
pub struct ActorCritic {
    /// Actor MLPs (one if shared).
    pub actors: Vec<Mlp>,
    /// Log-std parameters `[act_dim]` (the actor's own), one per actor.
    pub log_stds: Vec<Var>,
    /// Critic MLPs (one if shared), output `[B, 1]`.
    pub critics: Vec<Mlp>,
    n_agents: usize,
    shared: bool,
}

/// Input widths of the networks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NetDims {
    /// Actor input (policy obs, plus the one-hot id if enabled).
    pub actor_in: usize,
    /// Critic input (critic obs or global state, plus the one-hot id where used).
    pub critic_in: usize,
    /// Action dimension.
    pub act: usize,
}

impl NetDims {
    /// Widths for a config and raw env dims (`critic_raw`: critic obs or state dim).
    pub fn new(
        cfg: &NetworkConfig,
        n_agents: usize,
        policy: usize,
        critic_raw: usize,
        act: usize,
    ) -> Self {
        let id = |on: bool| if on { n_agents } else { 0 };
        let critic_id = cfg.critic_input == CriticInput::Centralized || cfg.agent_id;
        Self {
            actor_in: policy + id(cfg.agent_id),
            critic_in: critic_raw + id(critic_id),
            act,
        }
    }
}

impl ActorCritic {
    /// Builds the networks from `cfg`.
    pub fn new(
        cfg: &NetworkConfig,
        n_agents: usize,
        dims: NetDims,
        rng: &mut impl Rng,
        device: &Device,
    ) -> Result<Self> {
        let n_nets = if cfg.share_parameters { 1 } else { n_agents };
        Self::build(
            cfg,
            n_agents,
            &vec![dims; n_nets],
            cfg.share_parameters,
            rng,
            device,
        )
    }

    /// One actor and one critic per agent, net `k` with agent `k`'s widths `dims[k]`, whatever
    /// `cfg.share_parameters` says (agents of different widths cannot share a net).
    pub fn per_agent(
        cfg: &NetworkConfig,
        dims: &[NetDims],
        rng: &mut impl Rng,
        device: &Device,
    ) -> Result<Self> {
        Self::build(cfg, dims.len(), dims, false, rng, device)
    }

    fn build(
        cfg: &NetworkConfig,
        n_agents: usize,
        dims: &[NetDims],
        shared: bool,
        rng: &mut impl Rng,
        device: &Device,
    ) -> Result<Self> {
        let with_ends = |first: usize, hidden: &[usize], last: usize| -> Vec<usize> {
            [first]
                .into_iter()
                .chain(hidden.iter().copied())
                .chain([last])
                .collect()
        };
        let (mut actors, mut log_stds, mut critics) = (vec![], vec![], vec![]);
        for d in dims {
            let g = (cfg.hidden_gain, cfg.actor_out_gain);
            let a_dims = with_ends(d.actor_in, &cfg.actor_hidden, d.act);
            actors.push(Mlp::new(&a_dims, cfg.activation, g.0, g.1, rng, device)?);
            let ls = Tensor::full(cfg.init_std.ln(), d.act, device)?;
            log_stds.push(Var::from_tensor(&ls)?);
        }
        for d in dims {
            let g = (cfg.hidden_gain, cfg.critic_out_gain);
            let c_dims = with_ends(d.critic_in, &cfg.critic_hidden, 1);
            critics.push(Mlp::new(&c_dims, cfg.activation, g.0, g.1, rng, device)?);
        }
        Ok(Self {
            actors,
            log_stds,
            critics,
            n_agents,
            shared,
        })
    }

    /// Number of agents.
    pub fn n_agents(&self) -> usize {
        self.n_agents
    }

    /// The actor/critic index that serves `agent`: 0 for all agents when parameters are
    /// shared, the agent's own otherwise.
    pub fn net_of(&self, agent: usize) -> usize {
        if self.shared { 0 } else { agent }
    }

    /// `(net, first_row, rows)` blocks of an agent-major batch with `m` rows per agent.
    pub fn blocks(&self, m: usize) -> Vec<(usize, usize, usize)> {
        if self.shared {
            vec![(0, 0, m * self.n_agents)]
        } else {
            (0..self.n_agents).map(|k| (k, k * m, m)).collect()
        }
    }

    /// All trainable variables: actors, log-stds, critics (the optimizer's order).
    pub fn vars(&self) -> Vec<Var> {
        let a = self.actors.iter().map(|n| n.params().clone());
        let c = self.critics.iter().map(|n| n.params().clone());
        a.chain(self.log_stds.iter().cloned()).chain(c).collect()
    }

    /// Names of [`Self::vars`] in the same order (checkpoint keys).
    pub fn var_names(&self) -> Vec<String> {
        let n = self.actors.len();
        let a = (0..n).map(|k| format!("actor.{k}.params"));
        let s = (0..n).map(|k| format!("actor.{k}.log_std"));
        let c = (0..n).map(|k| format!("critic.{k}.params"));
        a.chain(s).chain(c).collect()
    }

    /// Action means `[n_agents·m, act]` for an agent-major input (inference, no graph; a
    /// narrower actor's rows are padded with zeros).
    pub fn infer_means(&self, x: &[f32], m: usize) -> Result<Vec<f32>> {
        self.infer(&self.actors, x, m)
    }

    /// Critic outputs `[n_agents·m]` for an agent-major input (inference, no graph).
    pub fn infer_values(&self, x: &[f32], m: usize) -> Result<Vec<f32>> {
        self.infer(&self.critics, x, m)
    }

    fn infer(&self, nets: &[Mlp], x: &[f32], m: usize) -> Result<Vec<f32>> {
        let (width, out_width) = row_widths(nets);
        let mut out = Vec::new();
        for (k, start, rows) in self.blocks(m) {
            let block = &x[start * width..(start + rows) * width];
            let d = nets[k].layout().input_dim();
            let y = if d == width {
                nets[k].infer(block, rows)?
            } else {
                let own: Vec<f32> = block
                    .chunks_exact(width)
                    .flat_map(|r| &r[..d])
                    .copied()
                    .collect();
                nets[k].infer(&own, rows)?
            };
            let o = nets[k].layout().output_dim();
            if o == out_width {
                out.extend(y);
            } else {
                for r in y.chunks_exact(o) {
                    out.extend_from_slice(r);
                    out.extend(std::iter::repeat_n(0.0, out_width - o));
                }
            }
        }
        Ok(out)
    }

    /// Action width of actor `k` (its own, not the padded row's).
    pub fn act_dim_of(&self, k: usize) -> usize {
        self.actors[k].layout().output_dim()
    }

    /// Log-std of net `k` as plain values.
    pub fn log_std_values(&self, k: usize) -> Result<Vec<f32>> {
        Ok(self.log_stds[k].to_vec1()?)
    }

    /// Training forward of the actors: means `[n_agents·m, act]` (padded as
    /// [`Self::infer_means`]).
    pub fn forward_means(&self, x: &Tensor, m: usize) -> Result<Tensor> {
        self.forward(&self.actors, x, m)
    }

    /// Training forward of the critics: values `[n_agents·m]`.
    pub fn forward_values(&self, x: &Tensor, m: usize) -> Result<Tensor> {
        Ok(self.forward(&self.critics, x, m)?.flatten_all()?)
    }

    fn forward(&self, nets: &[Mlp], x: &Tensor, m: usize) -> Result<Tensor> {
        let (width, out_width) = row_widths(nets);
        let parts: Vec<Tensor> = self
            .blocks(m)
            .into_iter()
            .map(|(k, start, rows)| {
                let block = x.narrow(0, start, rows)?;
                let d = nets[k].layout().input_dim();
                let block = if d == width {
                    block
                } else {
                    block.narrow(1, 0, d)?.contiguous()?
                };
                let y = nets[k].forward(&block)?;
                let o = nets[k].layout().output_dim();
                Ok(if o == out_width {
                    y
                } else {
                    y.pad_with_zeros(1, 0, out_width - o)?
                })
            })
            .collect::<Result<_>>()?;
        Ok(if parts.len() == 1 {
            parts[0].clone()
        } else {
            Tensor::cat(&parts, 0)?
        })
    }
}

/// `(input, output)` widths of a padded batch row for `nets`: the widest net's.
fn row_widths(nets: &[Mlp]) -> (usize, usize) {
    let widest = |f: fn(&Mlp) -> usize| nets.iter().map(f).max().unwrap_or(0);
    (
        widest(|n| n.layout().input_dim()),
        widest(|n| n.layout().output_dim()),
    )
}
