//! interplay-algos: PPO and MAPPO learners in candle.
#![allow(missing_docs)]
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
