//! interplay-benchmark: a benchmark people can cite for multi-agent algorithms on humanoid
//! interaction.
//!
//! - [`task`]: versioned task ids (`InteractionTrack-H1-v0`, `Hug-H1-v0`, ...) with frozen,
//!   hashed definitions and fixed train/test splits;
//! - [`protocol`]: the evaluation protocol, steppable from Rust or Python;
//! - [`policy`]: the [`policy::Policy`] trait with zero, random and trained policies (a
//!   checkpoint of any registered learner, see `interplay_experiment::learner`);
//! - [`leaderboard`]: results per task and method with budget and hardware, rendered as
//!   Markdown (mean ± 95 % CI, IQM with bootstrap intervals).

pub mod commands;
pub mod error;
mod interx;
pub mod leaderboard;
pub mod policy;
pub mod protocol;
pub mod runner;
pub mod task;

pub use error::{BenchmarkError, Result};
pub use leaderboard::{Entry, Leaderboard, SeedMetrics};
pub use policy::{Policy, RandomPolicy, TrainedPolicy, ZeroPolicy};
pub use protocol::{Protocol, ProtocolResult, ProtocolRun, run_policy};
pub use runner::BenchmarkRunner;
pub use task::{LoadedTask, TASKS, TaskInfo, TestSplit, task};
