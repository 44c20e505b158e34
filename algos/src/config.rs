//! Typed PPO / MAPPO configuration (serde; unknown keys are errors).
//!
//! Defaults follow rsl_rl's PPO (`marl_anchors.md` §3) unless noted; the experiment crate embeds
//! [`PpoConfig`] under `learner.ppo` in its YAML.

use serde::{Deserialize, Serialize};

use crate::error::{AlgoError, Result};
use crate::fastmath::Activation;

/// Learning-rate schedule.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LrSchedule {
    /// Constant `learning_rate`.
    Fixed,
    /// Linear decay from `learning_rate` to 0 over `anneal_iterations` (CleanRL).
    Linear,
    /// rsl_rl's rule per mini-batch: KL > 2·`desired_kl` → lr/1.5 (≥ 1e-5); KL < `desired_kl`/2 →
    /// lr·1.5 (≤ 1e-2).
    Adaptive,
}

/// Input of the critic.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CriticInput {
    /// The agent's own `critic` observation group (IPPO / parameter-shared PPO).
    Local,
    /// The env's global state plus the agent's one-hot id (MAPPO); dead agents see a zero state.
    Centralized,
}

/// How PPO scales the observation features whose space declares finite bounds (the env's
/// 0/1 contact masks, say).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BoundedObs {
    /// Running statistics, like every other feature (the default).
    Running,
    /// By their bounds: `[low, high]` maps onto `[−1, 1]`. Running statistics blow a mask
    /// entry that is rarely 1 up to the clip (a link touched in 0.1 % of the steps becomes
    /// `(1 − 0.001) / 0.03 ≈ 32`, clipped to 10) and one never seen in training up to it at
    /// once.
    Bounds,
}

/// Network architecture.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NetworkConfig {
    /// Actor hidden widths. Default `[512, 256, 128]` (legged_gym / HOVER).
    pub actor_hidden: Vec<usize>,
    /// Critic hidden widths. Default `[512, 256, 128]`.
    pub critic_hidden: Vec<usize>,
    /// Hidden activation. Default `elu`.
    pub activation: Activation,
    /// Initial action standard deviation (log-std parameter = ln of it). Default 1.0.
    pub init_std: f32,
    /// Orthogonal-init gain of hidden layers. Default √2 (CleanRL).
    pub hidden_gain: f32,
    /// Gain of the actor's mean head. Default 0.01 (CleanRL, MAPPO).
    pub actor_out_gain: f32,
    /// Gain of the critic's value head. Default 1.0.
    pub critic_out_gain: f32,
    /// One actor and one critic for all agents (`true`) or one per agent. Default `true`.
    /// Sharing needs agents alike ([`EnvSpec::agents_alike`]): when the agents' spaces differ
    /// (two robots of different joint counts) PPO builds one net pair per agent, of its own
    /// widths, whatever this says.
    ///
    /// [`EnvSpec::agents_alike`]: interplay_core::env::EnvSpec::agents_alike
    pub share_parameters: bool,
    /// Append the agent's one-hot id to the actor input. Default `false`.
    pub agent_id: bool,
    /// Critic input. Default `local`.
    pub critic_input: CriticInput,
}

impl Default for NetworkConfig {
    fn default() -> Self {
        Self {
            actor_hidden: vec![512, 256, 128],
            critic_hidden: vec![512, 256, 128],
            activation: Activation::Elu,
            init_std: 1.0,
            hidden_gain: std::f32::consts::SQRT_2,
            actor_out_gain: 0.01,
            critic_out_gain: 1.0,
            share_parameters: true,
            agent_id: false,
            critic_input: CriticInput::Local,
        }
    }
}

/// PPO hyperparameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PpoConfig {
    /// Rollout steps per env per iteration. Default 24.
    pub n_steps: usize,
    /// Epochs over the rollout per iteration. Default 5.
    pub n_epochs: usize,
    /// Mini-batches per epoch (over env×step; all agents of a sample go together). Default 4.
    pub n_minibatches: usize,
    /// Discount γ. Default 0.99.
    pub gamma: f32,
    /// GAE λ. Default 0.95.
    pub gae_lambda: f32,
    /// PPO ratio clip ε (also the value-clip range). Default 0.2.
    pub clip_coef: f32,
    /// Clipped value loss `max((v−R)², (v_old + clip(v−v_old, ±ε) − R)²)`. Default `true`.
    pub clip_value_loss: bool,
    /// Value-loss coefficient (the value loss is ½·MSE). Default 1.0.
    pub value_coef: f32,
    /// Entropy-bonus coefficient. Default 0.01.
    pub entropy_coef: f32,
    /// Global gradient-norm clip. Default 1.0.
    pub max_grad_norm: f32,
    /// Initial learning rate (one Adam over actor + critic). Default 1e-3.
    pub learning_rate: f64,
    /// Learning-rate schedule. Default `adaptive`.
    pub lr_schedule: LrSchedule,
    /// Target KL of the adaptive schedule. Default 0.01.
    pub desired_kl: f64,
    /// Iterations of the `linear` schedule. Default 1500.
    pub anneal_iterations: u64,
    /// Adam ε. Default 1e-8 (PyTorch).
    pub adam_eps: f64,
    /// Normalize advantages over the whole rollout (active samples). Default `true`.
    pub normalize_advantages: bool,
    /// Regress normalized returns with running statistics (MAPPO `ValueNorm`). Default `true`.
    pub value_normalization: bool,
    /// Empirical observation normalization (policy and critic inputs). Default `true`.
    pub obs_normalization: bool,
    /// Clip of normalized observations. Default 10.
    pub obs_clip: f32,
    /// Scaling of the bounded observation features when `obs_normalization` is on; `None`
    /// (the default) is [`BoundedObs::Running`].
    pub bounded_obs: Option<BoundedObs>,
    /// Seed of the learner's generator (init, sampling, shuffling). Default 0.
    pub seed: u64,
    /// Networks.
    pub network: NetworkConfig,
}

impl Default for PpoConfig {
    fn default() -> Self {
        Self {
            n_steps: 24,
            n_epochs: 5,
            n_minibatches: 4,
            gamma: 0.99,
            gae_lambda: 0.95,
            clip_coef: 0.2,
            clip_value_loss: true,
            value_coef: 1.0,
            entropy_coef: 0.01,
            max_grad_norm: 1.0,
            learning_rate: 1e-3,
            lr_schedule: LrSchedule::Adaptive,
            desired_kl: 0.01,
            anneal_iterations: 1500,
            adam_eps: 1e-8,
            normalize_advantages: true,
            value_normalization: true,
            obs_normalization: true,
            obs_clip: 10.0,
            bounded_obs: None,
            seed: 0,
            network: NetworkConfig::default(),
        }
    }
}

/// The widest hidden layer accepted (a 65536 × 65536 f32 layer is already 16 GiB).
pub const MAX_HIDDEN_WIDTH: usize = 65_536;

impl PpoConfig {
    /// Checks value ranges; the error names the key.
    pub fn validate(&self) -> Result<()> {
        let bad = |key, msg: &str| {
            Err(AlgoError::Config {
                key,
                msg: msg.to_owned(),
            })
        };
        if self.n_steps == 0 {
            return bad("n_steps", "must be >= 1");
        }
        if self.n_epochs == 0 {
            return bad("n_epochs", "must be >= 1");
        }
        if self.n_minibatches == 0 {
            return bad("n_minibatches", "must be >= 1");
        }
        if !(0.0..=1.0).contains(&self.gamma) {
            return bad("gamma", "must be in [0, 1]");
        }
        if !(0.0..=1.0).contains(&self.gae_lambda) {
            return bad("gae_lambda", "must be in [0, 1]");
        }
        if self.learning_rate.is_nan() || self.learning_rate <= 0.0 {
            return bad("learning_rate", "must be > 0");
        }
        if self.network.init_std.is_nan() || self.network.init_std <= 0.0 {
            return bad("network.init_std", "must be > 0");
        }
        if self.clip_coef.is_nan() || self.clip_coef <= 0.0 {
            return bad("clip_coef", "must be > 0");
        }
        // A zero width has no weights to split (the MLP's row chunks would be empty); a
        // huge one allocates until the machine runs out of memory.
        let widths = [
            ("network.actor_hidden", &self.network.actor_hidden),
            ("network.critic_hidden", &self.network.critic_hidden),
        ];
        for (key, widths) in widths {
            if widths.iter().any(|&w| w == 0 || w > MAX_HIDDEN_WIDTH) {
                return bad(
                    key,
                    &format!("every width must be in 1..={MAX_HIDDEN_WIDTH}, got {widths:?}"),
                );
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_round_trip_and_unknown_keys() {
        let c: PpoConfig =
            serde_json::from_str(r#"{"gamma": 0.9, "network": {"critic_input": "centralized"}}"#)
                .expect("parses");
        assert_eq!(c.gamma, 0.9);
        assert_eq!(c.network.critic_input, CriticInput::Centralized);
        assert_eq!(c.n_steps, 24);
        let e = serde_json::from_str::<PpoConfig>(r#"{"gama": 0.9}"#).unwrap_err();
        assert!(e.to_string().contains("gama"));
        let e = serde_json::from_str::<PpoConfig>(r#"{"network": {"width": 3}}"#).unwrap_err();
        assert!(e.to_string().contains("width"));
        let bad = PpoConfig {
            gamma: 1.5,
            ..PpoConfig::default()
        };
        assert!(bad.validate().unwrap_err().to_string().contains("`gamma`"));
    }

    #[test]
    fn zero_or_huge_hidden_widths_are_errors() {
        for widths in [vec![0], vec![64, 0], vec![MAX_HIDDEN_WIDTH + 1]] {
            let mut c = PpoConfig::default();
            c.network.actor_hidden = widths.clone();
            let e = c.validate().expect_err("actor");
            assert!(e.to_string().contains("network.actor_hidden"), "{e}");
            let mut c = PpoConfig::default();
            c.network.critic_hidden = widths;
            let e = c.validate().expect_err("critic");
            assert!(e.to_string().contains("network.critic_hidden"), "{e}");
        }
    }
}
