//! interplay-algos: PPO and MAPPO learners in candle, trained against
//! [`interplay_core::env::VecMultiAgentEnv`].
//!
//! - [`ppo::Ppo`]: PPO with a shared or per-agent Gaussian actor and a local (IPPO) or
//!   centralized (MAPPO) critic; GAE with truncation bootstrapping, value and observation
//!   normalization, clipped losses, global grad-norm clipping, fixed / linear / adaptive-KL
//!   learning rate, death masking. Configured by [`config::PpoConfig`].
//! - [`mlp::Mlp`]: the networks; on CPU a fused candle op (gemm + vectorized ELU, hand-written
//!   backward) replaces candle's composed ops, which remain for other devices.
//! - [`checkpoint`]: safetensors checkpoints with exact resume; [`logger`]: metrics JSONL/CSV;
//!   [`trainer`]: the [`trainer::Algorithm`] trait and the training driver.
//! - [`testenvs`]: Pendulum-v1 and a 2-agent cooperative task for validation.
pub mod buffer;
pub mod checkpoint;
pub mod config;
pub mod distributions;
pub mod error;
pub mod fastmath;
pub mod gae;
pub mod init;
pub mod logger;
pub mod loss;
pub mod mlp;
pub mod normalizer;
pub mod optim;
pub mod policy;
pub mod ppo;
pub mod testenvs;
pub mod trainer;
