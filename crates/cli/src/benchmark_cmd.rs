//! `interplay benchmark ...`: tasks, the evaluation protocol and the leaderboard
//! (`interplay-benchmark`; see docs/benchmark.md).

use std::path::PathBuf;

use clap::Subcommand;
use interplay_benchmark::commands;

/// Benchmark subcommands.
#[derive(Debug, Subcommand)]
pub enum BenchmarkCommand {
    /// List the versioned tasks.
    List,
    /// Print a task's frozen definition, its hash and its train/test splits.
    Show {
        /// Task id, e.g. `Hug-H1-v0`.
        task: String,
        /// Override a key (e.g. `data.path=...` for the Inter-X task).
        #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
        set: Vec<String>,
    },
    /// Run the evaluation protocol on a task's test split; prints the metrics JSON.
    Eval {
        /// Task id.
        task: String,
        /// `zero`, `random`, a run directory (its newest checkpoint) or a checkpoint file.
        #[arg(long)]
        policy: String,
        /// Seed of the random policy.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Override a key (changes the definition hash unless it is a path like data.path).
        #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
        set: Vec<String>,
        /// Also write the JSON here.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Recompute the zero-action and random rows of tasks with the protocol.
    Baselines {
        /// Tasks (default: every built-in task).
        tasks: Vec<String>,
        /// The leaderboard file.
        #[arg(long, default_value = commands::LEADERBOARD)]
        leaderboard: PathBuf,
        /// Compare with the file instead of writing it; fail on a difference.
        #[arg(long)]
        check: bool,
    },
    /// Add a method's row from protocol result files (one per seed) to the leaderboard.
    Add {
        /// Result JSON files written by `benchmark eval --out`.
        results: Vec<PathBuf>,
        /// Method name for the row.
        #[arg(long)]
        method: String,
        /// Training budget per seed in env steps.
        #[arg(long)]
        budget: u64,
        /// Free text: config, code link, remarks.
        #[arg(long, default_value = "")]
        notes: String,
        /// The leaderboard file.
        #[arg(long, default_value = commands::LEADERBOARD)]
        leaderboard: PathBuf,
    },
    /// Add rows for every task and method (ippo / mappo) of a grid run of task files.
    AddGrid {
        /// The grid summary `<output_dir>/<grid>.grid.json`.
        summary: PathBuf,
        /// Free text for every row.
        #[arg(long, default_value = "")]
        notes: String,
        /// The leaderboard file.
        #[arg(long, default_value = commands::LEADERBOARD)]
        leaderboard: PathBuf,
    },
}

/// Runs a benchmark subcommand; returns what to print.
pub fn run(cmd: &BenchmarkCommand) -> Result<String, interplay_benchmark::BenchmarkError> {
    match cmd {
        BenchmarkCommand::List => Ok(commands::list()),
        BenchmarkCommand::Show { task, set } => commands::show(task, set),
        BenchmarkCommand::Eval {
            task,
            policy,
            seed,
            set,
            out,
        } => commands::eval(task, policy, *seed, set, out.as_deref()),
        BenchmarkCommand::Baselines {
            tasks,
            leaderboard,
            check,
        } => {
            let tasks = if tasks.is_empty() {
                interplay_benchmark::TASKS
                    .iter()
                    .filter(|t| matches!(t.test, interplay_benchmark::TestSplit::Clips(_)))
                    .map(|t| t.id.to_owned())
                    .collect()
            } else {
                tasks.clone()
            };
            commands::baselines(&tasks, leaderboard, *check)
        }
        BenchmarkCommand::Add {
            results,
            method,
            budget,
            notes,
            leaderboard,
        } => commands::leaderboard_add(results, method, *budget, notes, leaderboard),
        BenchmarkCommand::AddGrid {
            summary,
            notes,
            leaderboard,
        } => commands::leaderboard_add_grid(summary, notes, leaderboard),
    }
}
