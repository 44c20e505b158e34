//! Training runs of benchmark tasks end with the task's protocol on its test split.

use std::path::Path;

use interplay_experiment::LoadedExperiment;
use interplay_experiment::run::{Runner, RunnerError};
use interplay_experiment::train::TrainRunner;
use serde_json::Value;

use crate::error::{BenchmarkError, Result};
use crate::policy::TrainedPolicy;
use crate::protocol::{ProtocolResult, run_policy};
use crate::task::{LoadedTask, task};

/// The grid runner: trains every cell as [`TrainRunner`] does; a cell whose experiment is a
/// benchmark task (its `name` is a task id) trains on the task's train split and is then
/// evaluated with the protocol, written to `benchmark.json` and added to the summary under
/// `benchmark` (the protocol's overall metrics).
#[derive(Debug, Default)]
pub struct BenchmarkRunner;

impl Runner for BenchmarkRunner {
    fn run(
        &self,
        exp: &LoadedExperiment,
        run_dir: &Path,
        threads: usize,
    ) -> std::result::Result<Value, RunnerError> {
        train_then_protocol(exp, run_dir, threads, false)
    }

    fn resume(
        &self,
        exp: &LoadedExperiment,
        run_dir: &Path,
        threads: usize,
    ) -> std::result::Result<Value, RunnerError> {
        train_then_protocol(exp, run_dir, threads, true)
    }
}

/// Trains (or continues) the cell as [`TrainRunner`] does; a task cell then runs the protocol.
fn train_then_protocol(
    exp: &LoadedExperiment,
    run_dir: &Path,
    threads: usize,
    resume: bool,
) -> std::result::Result<Value, RunnerError> {
    let train = |e: &LoadedExperiment| {
        if resume {
            TrainRunner.resume(e, run_dir, threads)
        } else {
            TrainRunner.run(e, run_dir, threads)
        }
    };
    let Some(t) = as_task(exp)? else {
        return train(exp);
    };
    let mut summary = train(&t.train)?;
    let result = evaluate_run(&t, run_dir)?;
    if let Some(obj) = summary.as_object_mut() {
        obj.insert(
            "benchmark".into(),
            serde_json::to_value(&result.report.all)?,
        );
    }
    Ok(summary)
}

/// The task an experiment is (its name is a registered id), applied to its config.
pub fn as_task(exp: &LoadedExperiment) -> Result<Option<LoadedTask>> {
    match task(&exp.experiment.name) {
        Ok(info) => Ok(Some(info.from_config(exp.config.clone())?)),
        Err(_) => Ok(None),
    }
}

/// Runs the protocol on the newest valid checkpoint of a run and writes `benchmark.json`.
pub fn evaluate_run(t: &LoadedTask, run_dir: &Path) -> Result<ProtocolResult> {
    let ckpt = crate::commands::newest_checkpoint(run_dir)?;
    let run = t.start_protocol()?;
    let mut policy = TrainedPolicy::load(&ckpt, run.spec(), run_dir.display().to_string())?;
    let result = run_policy(run, &mut policy)?;
    let path = run_dir.join("benchmark.json");
    let text = serde_json::to_string_pretty(&result).unwrap_or_default() + "\n";
    interplay_core::io::write_atomic(&path, text).map_err(|e| BenchmarkError::File {
        path,
        message: e.to_string(),
    })?;
    Ok(result)
}
