//! Benchmark errors: each names the task, policy or file it is about.

use std::path::PathBuf;

/// Result alias of this crate.
pub type Result<T, E = BenchmarkError> = std::result::Result<T, E>;

/// Why a benchmark step failed.
#[derive(Debug, thiserror::Error)]
pub enum BenchmarkError {
    /// No task has this id.
    #[error("unknown task `{id}` (known: {known})")]
    UnknownTask {
        /// The id asked for.
        id: String,
        /// Every registered id, comma separated.
        known: String,
    },
    /// The task's experiment could not be loaded or built.
    #[error("task {task}: {source}")]
    Experiment {
        /// Task id.
        task: String,
        /// The experiment error (names file, key path and line).
        #[source]
        source: interplay_experiment::ExperimentError,
    },
    /// The env failed while running the protocol.
    #[error("task {task}: env: {message}")]
    Env {
        /// Task id.
        task: String,
        /// What failed.
        message: String,
    },
    /// The policy failed or returned actions of the wrong shape.
    #[error("policy {policy}: {message}")]
    Policy {
        /// Policy name or checkpoint path.
        policy: String,
        /// What failed.
        message: String,
    },
    /// A leaderboard or result file could not be read or written.
    #[error("{}: {message}", path.display())]
    File {
        /// The file.
        path: PathBuf,
        /// What failed.
        message: String,
    },
}

/// A benchmark failure inside a grid cell: a task experiment that does not load is the
/// user's input (`interplay train`/`grid` exit 2); the rest happened while running.
impl From<BenchmarkError> for interplay_experiment::run::RunnerError {
    fn from(e: BenchmarkError) -> Self {
        match e {
            BenchmarkError::Experiment { source, .. } => Self::Experiment(source),
            other => Self::other(other),
        }
    }
}
