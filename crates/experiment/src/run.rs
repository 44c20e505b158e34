//! Run directories and the local grid scheduler.
//!
//! A run directory `<output_dir>/<experiment>/<run-id>/` holds `config.resolved.yaml`,
//! `config.hash`, `status.json` and whatever the runner writes (metrics, checkpoints,
//! eval). Every file is written atomically. A cell whose `status.json` says
//! `completed` with the same config hash is skipped on the next grid run; one that says
//! `running` (killed) or `failed` with the same hash continues from its newest valid
//! checkpoint ([`Runner::resume`]) unless the grid runs with `force`; so does any cell whose
//! config differs only in [`RESUME_FREE_KEYS`] (a grid whose `run.iterations` was raised).
//!
//! Run-directory rules ([`open_run`], used by `train` and by grid cells; see
//! `docs/reliability.md`): a writer holds an exclusive lock on `run.lock` for as long as it
//! writes (a second writer fails at once; the lock dies with its process, so `kill -9`
//! leaves nothing to clean up); a new run never replaces a directory that holds a run unless
//! forced (then the old contents are removed first); a resume whose config differs from the
//! run's in more than [`RESUME_FREE_KEYS`] is refused unless forced, and a resume with any
//! change keeps the previous config beside the new one as `config.<old hash>.yaml`.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use interplay_core::io::write_atomic;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::LoadedExperiment;
use crate::grid::{Cell, Grid};

/// Why a run (training, evaluation, a grid cell) failed. [`RunnerError::is_input`] tells a
/// bad experiment or run directory (the user's to fix; `interplay train` exits 2) from a
/// failure once the run has started (exit 1).
#[derive(Debug, thiserror::Error)]
pub enum RunnerError {
    /// The experiment is not usable (a key, a file, a clip), with its file and line.
    #[error(transparent)]
    Experiment(#[from] crate::ExperimentError),
    /// The run directory cannot be used (held by another writer, holds another run).
    #[error(transparent)]
    RunDir(#[from] RunDirError),
    /// The learner failed (non-finite values, a checkpoint that does not load).
    #[error(transparent)]
    Learner(#[from] interplay_algos::error::AlgoError),
    /// No registered learner has the name a config or checkpoint gives.
    #[error(transparent)]
    UnknownLearner(#[from] crate::learner::UnknownLearner),
    /// The env failed to build.
    #[error(transparent)]
    Env(#[from] interplay_envs::EnvsError),
    /// The env failed to reset or step.
    #[error(transparent)]
    Step(#[from] interplay_core::env::EnvError),
    /// A video frame or GIF could not be made.
    #[error(transparent)]
    Render(#[from] interplay_render::RenderError),
    /// A file could not be written or read, or another failure described in words.
    #[error("{0}")]
    Failed(String),
    /// An error of another crate's runner or learner.
    #[error(transparent)]
    Other(Box<dyn std::error::Error + Send + Sync>),
}

impl RunnerError {
    /// Whether the user's input is at fault (the experiment or the run directory), not a
    /// failure of the run itself.
    pub fn is_input(&self) -> bool {
        matches!(
            self,
            Self::Experiment(_) | Self::RunDir(_) | Self::UnknownLearner(_)
        )
    }

    /// Wraps any other error.
    pub fn other(e: impl std::error::Error + Send + Sync + 'static) -> Self {
        Self::Other(Box::new(e))
    }
}

impl From<String> for RunnerError {
    fn from(message: String) -> Self {
        Self::Failed(message)
    }
}

impl From<&str> for RunnerError {
    fn from(message: &str) -> Self {
        Self::Failed(message.to_owned())
    }
}

impl From<serde_json::Error> for RunnerError {
    fn from(e: serde_json::Error) -> Self {
        Self::Failed(format!("JSON: {e}"))
    }
}

/// Runs one experiment into its run directory (training, evaluation, ...).
pub trait Runner: Sync {
    /// Runs `experiment` with `threads` worker threads; returns a JSON summary (final metrics).
    fn run(
        &self,
        experiment: &LoadedExperiment,
        run_dir: &Path,
        threads: usize,
    ) -> Result<Value, RunnerError>;

    /// [`Runner::run`] for a run directory that holds an interrupted run of the same config:
    /// continue it where it stopped. Runners that cannot resume start over (the default).
    fn resume(
        &self,
        experiment: &LoadedExperiment,
        run_dir: &Path,
        threads: usize,
    ) -> Result<Value, RunnerError> {
        self.run(experiment, run_dir, threads)
    }
}

/// State of one run, as stored in `status.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "state")]
pub enum RunState {
    /// Started and not finished (or killed).
    Running,
    /// Finished; `summary` is what the runner returned.
    Completed {
        /// The runner's summary.
        summary: Value,
    },
    /// Failed with an error message.
    Failed {
        /// What went wrong.
        error: String,
    },
}

/// `status.json` of a run directory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunStatus {
    /// Content hash of the resolved config the run used.
    pub config_hash: String,
    /// Wall time so far, seconds.
    pub seconds: f64,
    /// The state.
    #[serde(flatten)]
    pub state: RunState,
}

/// The outcome of one cell in a grid run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CellOutcome {
    /// The cell id.
    pub id: String,
    /// Its run directory (absent when the config did not load).
    pub run_dir: Option<PathBuf>,
    /// `completed`, `skipped` (already completed), or `failed`.
    pub status: &'static str,
    /// The runner's summary, or the error text.
    pub detail: Value,
    /// Wall time, seconds.
    pub seconds: f64,
}

/// Options of a local grid run.
#[derive(Debug, Clone)]
pub struct GridOptions {
    /// Cells run at the same time.
    pub workers: usize,
    /// Total thread budget, shared evenly by the workers (0: every core).
    pub threads: usize,
    /// Rerun cells that already completed.
    pub force: bool,
}

/// The run directory of an experiment: `<run.output_dir>/<name>/<run_id>`.
pub fn run_dir(experiment: &LoadedExperiment, run_id: &str) -> PathBuf {
    let root = &experiment.resolved.output_dir;
    root.join(crate::grid::slug(&experiment.experiment.name))
        .join(run_id)
}

/// [`run_dir`] for a run id a user gave (default `seed<first seed>`), refused unless it is one
/// plain name ([`interplay_core::io::check_name`]): `../x`, `/abs` or `""` would put the run
/// outside `<run.output_dir>/<name>/`.
pub fn run_dir_for(
    experiment: &LoadedExperiment,
    run_id: Option<&str>,
) -> Result<PathBuf, RunDirError> {
    let id = match run_id {
        Some(id) => {
            interplay_core::io::check_name(id).map_err(|e| RunDirError::BadId {
                message: e.to_string(),
            })?;
            id.to_owned()
        }
        None => format!(
            "seed{}",
            experiment
                .experiment
                .run
                .seeds
                .first()
                .copied()
                .unwrap_or(0)
        ),
    };
    Ok(run_dir(experiment, &id))
}

/// Keys a resume may change without `--force`: they do not change what the run computed so
/// far (more iterations continue the same run; thread counts do not change the numbers; a run
/// copied or moved under another output directory continues there). `run.iterations` may
/// only rise: a run cannot be continued to fewer iterations than it has.
pub const RESUME_FREE_KEYS: [&str; 3] = ["run.iterations", "run.threads", "run.output_dir"];

/// How [`open_run`] treats a directory that already holds a run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct OpenRun {
    /// Continue the run that is there.
    pub resume: bool,
    /// Replace the run that is there (without `resume`), or resume it with a changed config.
    pub force: bool,
}

/// An exclusive hold on a run directory (its `run.lock`), released on drop or process exit.
#[derive(Debug)]
pub struct RunLock {
    _file: std::fs::File,
}

/// Why a run directory cannot be opened.
#[derive(Debug, thiserror::Error)]
pub enum RunDirError {
    /// The run id is not one plain name.
    #[error("run id (--run-id) {message}")]
    BadId {
        /// What is wrong with it.
        message: String,
    },
    /// Creating, locking, reading or clearing the directory failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Another process holds the lock.
    #[error("{}: another process is writing this run (it holds {}); wait for it or use another --run-id", dir.display(), dir.join(LOCK_FILE).display())]
    Locked {
        /// The run directory.
        dir: PathBuf,
    },
    /// The directory holds a run and neither resume nor force was asked for.
    #[error("{}: holds a run already ({state}); `--resume` continues it, `--force` replaces it, or choose another `--run-id` (Python's `train`: `resume=True`, `force=True`, `run_id=`)", dir.display())]
    Exists {
        /// The run directory.
        dir: PathBuf,
        /// Its `status.json` state, or `started` when there is none.
        state: String,
    },
    /// A resume whose config changed in keys that matter.
    #[error("{}: the config changed since the run started ({keys}); its checkpoints do not match it. `--force` resumes anyway (the run then keeps both configs), or start a new run with another `--run-id` (Python's `train`: `force=True`, `run_id=`)", dir.display())]
    Changed {
        /// The run directory.
        dir: PathBuf,
        /// The changed keys.
        keys: String,
    },
}

/// The lock file of a run directory.
pub const LOCK_FILE: &str = "run.lock";

/// Opens `dir` for writing the run of `experiment` under the run-directory rules (module
/// docs): takes the lock, refuses or clears an existing run, keeps a previous config, and
/// writes the resolved config and its hash. Call it after the experiment validated: nothing
/// of an existing run is touched before.
pub fn open_run(
    experiment: &LoadedExperiment,
    dir: &Path,
    how: OpenRun,
) -> Result<RunLock, RunDirError> {
    let io = |path: &Path| {
        let path = path.to_owned();
        move |source| RunDirError::Io { path, source }
    };
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let lock_path = dir.join(LOCK_FILE);
    let file = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&lock_path)
        .map_err(io(&lock_path))?;
    match file.try_lock() {
        Ok(()) => {}
        Err(std::fs::TryLockError::WouldBlock) => {
            return Err(RunDirError::Locked {
                dir: dir.to_owned(),
            });
        }
        Err(std::fs::TryLockError::Error(e)) => return Err(io(&lock_path)(e)),
    }
    let lock = RunLock { _file: file };
    let old_hash = std::fs::read_to_string(dir.join("config.hash"))
        .ok()
        .map(|h| h.trim().to_owned());
    let new_hash = experiment.config.hash();
    match (&old_hash, how.resume) {
        (None, _) => {}
        (Some(_), false) if !how.force => {
            let state = match read_status(dir).map(|s| s.state) {
                Some(RunState::Completed { .. }) => "completed",
                Some(RunState::Running) => "running or killed",
                Some(RunState::Failed { .. }) => "failed",
                None => "started",
            };
            return Err(RunDirError::Exists {
                dir: dir.to_owned(),
                state: state.into(),
            });
        }
        (Some(_), false) => clear_run_dir(dir)?,
        (Some(old), true) if *old != new_hash => {
            let change = config_change(dir, experiment);
            if !(change.resume_free || how.force) {
                return Err(RunDirError::Changed {
                    dir: dir.to_owned(),
                    keys: change.keys.join(", "),
                });
            }
            let keys = change.keys;
            // Both configs stay: the one the run started with under its hash.
            let from = dir.join("config.resolved.yaml");
            let to = dir.join(format!("config.{}.yaml", &old[..old.len().min(12)]));
            if from.is_file() && !to.exists() {
                std::fs::rename(&from, &to).map_err(io(&to))?;
            }
            tracing::warn!(
                "{}: resuming with a changed config ({}); the previous one is kept as {}",
                dir.display(),
                keys.join(", "),
                to.display()
            );
        }
        (Some(_), true) => {}
    }
    prepare_run_dir(experiment, dir).map_err(io(dir))?;
    Ok(lock)
}

/// Removes everything of a run directory but its lock (a forced new run starts empty, so no
/// checkpoint or metrics row of the old run is mistaken for one of the new).
fn clear_run_dir(dir: &Path) -> Result<(), RunDirError> {
    let io = |path: PathBuf| move |source| RunDirError::Io { path, source };
    for entry in std::fs::read_dir(dir).map_err(io(dir.to_owned()))? {
        let entry = entry.map_err(io(dir.to_owned()))?;
        let path = entry.path();
        if entry.file_name() == LOCK_FILE {
            continue;
        }
        let removed = if entry.file_type().is_ok_and(|t| t.is_dir()) {
            std::fs::remove_dir_all(&path)
        } else {
            std::fs::remove_file(&path)
        };
        removed.map_err(io(path))?;
    }
    Ok(())
}

/// How a run's stored config differs from the one it would continue with.
struct ConfigChange {
    /// `key: old -> new` for every changed key (`config` when the stored one cannot be read).
    keys: Vec<String>,
    /// Every change is in [`RESUME_FREE_KEYS`], and `run.iterations` did not go down.
    resume_free: bool,
}

fn config_change(dir: &Path, experiment: &LoadedExperiment) -> ConfigChange {
    let stored = crate::load_config(&dir.join("config.resolved.yaml"), &[] as &[&str]);
    let Ok(stored) = stored else {
        return ConfigChange {
            keys: vec!["config".into()],
            resume_free: false,
        };
    };
    let mut keys = Vec::new();
    diff_keys("", stored.value(), experiment.config.value(), &mut keys);
    if keys.is_empty() {
        keys.push("config".into());
    }
    let only_free = keys.iter().all(|k| {
        RESUME_FREE_KEYS
            .iter()
            .any(|f| k.strip_prefix(f).is_some_and(|rest| rest.starts_with(':')))
    });
    // A config without the key trains the schema's default number of iterations.
    let iterations = |v: &Value| {
        v.pointer("/run/iterations")
            .and_then(Value::as_u64)
            .unwrap_or(crate::schema::RunSection::default().iterations)
    };
    let lowered = iterations(experiment.config.value()) < iterations(stored.value());
    ConfigChange {
        resume_free: only_free && !lowered,
        keys,
    }
}

fn diff_keys(prefix: &str, a: &Value, b: &Value, out: &mut Vec<String>) {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let mut names: Vec<&String> = x.keys().chain(y.keys()).collect();
            names.sort();
            names.dedup();
            for k in names {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                let null = Value::Null;
                diff_keys(
                    &key,
                    x.get(k).unwrap_or(&null),
                    y.get(k).unwrap_or(&null),
                    out,
                );
            }
        }
        _ if a != b => out.push(format!("{prefix}: {} -> {}", brief(a), brief(b))),
        _ => {}
    }
}

/// A value for a message: strings in backticks, anything else as compact JSON, cut short.
fn brief(v: &Value) -> String {
    let text = match v {
        Value::String(s) => s.clone(),
        other => other.to_string(),
    };
    let mut short: String = text.chars().take(40).collect();
    if short.len() < text.len() {
        short.push('…');
    }
    format!("`{short}`")
}

/// Creates the run directory and writes the resolved config and its hash (only through
/// [`open_run`], which decides whether an existing run may be written).
fn prepare_run_dir(experiment: &LoadedExperiment, dir: &Path) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let hash = experiment.config.hash();
    let yaml = format!("# config hash: {hash}\n{}", experiment.config.to_yaml());
    write_atomic(dir.join("config.resolved.yaml"), yaml)?;
    let anchors = serde_json::to_string_pretty(&experiment.resolved.paths)?;
    write_atomic(dir.join(crate::RUN_PATHS_FILE), format!("{anchors}\n"))?;
    write_atomic(dir.join("config.hash"), format!("{hash}\n"))
}

/// Reads `status.json`, if present and well-formed.
pub fn read_status(dir: &Path) -> Option<RunStatus> {
    let text = std::fs::read_to_string(dir.join("status.json")).ok()?;
    serde_json::from_str(&text).ok()
}

/// Writes `status.json` (atomically).
pub fn write_status(dir: &Path, status: &RunStatus) -> std::io::Result<()> {
    let text = serde_json::to_string_pretty(status).map_err(std::io::Error::other)?;
    write_atomic(dir.join("status.json"), text)
}

/// Runs every cell with `options.workers` parallel workers. A failing cell (error or
/// panic) is recorded and the others go on. The summary goes to
/// `<output_dir of the first cell>/<grid name>.grid.json`.
pub fn run_grid(grid: &Grid, runner: &dyn Runner, options: &GridOptions) -> Vec<CellOutcome> {
    let workers = options.workers.clamp(1, grid.cells.len().max(1));
    let total = if options.threads == 0 {
        available_threads()
    } else {
        options.threads
    };
    let threads = (total / workers).max(1);
    let next = AtomicUsize::new(0);
    let outcomes = Mutex::new(Vec::new());
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| {
                while let Some(cell) = grid.cells.get(next.fetch_add(1, Ordering::SeqCst)) {
                    let outcome = run_cell(grid, cell, runner, threads, options.force);
                    tracing::info!(cell = %outcome.id, status = outcome.status, "grid cell done");
                    outcomes
                        .lock()
                        .unwrap_or_else(|p| p.into_inner())
                        .push(outcome);
                }
            });
        }
    });
    let mut outcomes = outcomes.into_inner().unwrap_or_else(|p| p.into_inner());
    outcomes.sort_by_key(|o| grid.cells.iter().position(|c| c.id == o.id));
    write_grid_summary(grid, &outcomes);
    outcomes
}

fn available_threads() -> usize {
    std::thread::available_parallelism().map_or(1, usize::from)
}

/// `run.threads` as used: 0 stays 0 (every core); more threads than cores are clamped to the
/// core count (`run.threads: 100000` would spawn that many threads for nothing). The results
/// do not depend on the thread count.
pub fn clamp_threads(threads: usize) -> usize {
    let cores = available_threads();
    if threads > cores {
        tracing::warn!("run.threads = {threads} is more than the {cores} cores; using {cores}");
        return cores;
    }
    threads
}

fn run_cell(
    grid: &Grid,
    cell: &Cell,
    runner: &dyn Runner,
    threads: usize,
    force: bool,
) -> CellOutcome {
    let start = Instant::now();
    let failed = |run_dir: Option<PathBuf>, error: String| CellOutcome {
        id: cell.id.clone(),
        run_dir,
        status: "failed",
        detail: Value::String(error),
        seconds: start.elapsed().as_secs_f64(),
    };
    let experiment = match grid.load_cell(cell) {
        Ok(e) => e,
        Err(e) => return failed(None, e.to_string()),
    };
    let run_id = cell
        .id
        .rsplit_once('/')
        .map_or(cell.id.as_str(), |(_, r)| r);
    let dir = run_dir(&experiment, run_id);
    let hash = experiment.config.hash();
    let previous = read_status(&dir).filter(|_| !force);
    if let Some(RunStatus {
        state: RunState::Completed { summary },
        config_hash,
        ..
    }) = &previous
        && *config_hash == hash
    {
        return CellOutcome {
            id: cell.id.clone(),
            run_dir: Some(dir),
            status: "skipped",
            detail: summary.clone(),
            seconds: 0.0,
        };
    }
    // Killed (still `running`) or failed with this very config, or any run whose config
    // differs only in `RESUME_FREE_KEYS` (the grid's `run.iterations` raised, say):
    // continue from its newest checkpoint, as `interplay train --resume` would. Any other
    // change is refused by `open_run`, with the keys that changed.
    let resume = previous.is_some();
    let status = |state, seconds| RunStatus {
        config_hash: hash.clone(),
        seconds,
        state,
    };
    // A run of another config there (another grid's cell of the same name) is not replaced
    // unless forced; the lock keeps two grids off one cell.
    let how = OpenRun { resume, force };
    let _lock = match open_run(&experiment, &dir, how) {
        Ok(lock) => lock,
        Err(e) => return failed(Some(dir.clone()), e.to_string()),
    };
    if let Err(e) = write_status(&dir, &status(RunState::Running, 0.0)) {
        return failed(
            Some(dir.clone()),
            format!("{}: cannot write run directory: {e}", dir.display()),
        );
    }
    let result = catch_unwind(AssertUnwindSafe(|| {
        if resume {
            tracing::info!(cell = %cell.id, "continuing an interrupted run");
            runner.resume(&experiment, &dir, threads)
        } else {
            runner.run(&experiment, &dir, threads)
        }
    }));
    let seconds = start.elapsed().as_secs_f64();
    let (state, outcome) = match result {
        Ok(Ok(summary)) => (
            RunState::Completed {
                summary: summary.clone(),
            },
            ("completed", summary),
        ),
        Ok(Err(e)) => (
            RunState::Failed {
                error: e.to_string(),
            },
            ("failed", Value::String(e.to_string())),
        ),
        Err(panic) => {
            let error = format!("panicked: {}", panic_text(&panic));
            (
                RunState::Failed {
                    error: error.clone(),
                },
                ("failed", Value::String(error)),
            )
        }
    };
    if let Err(e) = write_status(&dir, &status(state, seconds)) {
        tracing::warn!(dir = %dir.display(), "cannot write status.json: {e}");
    }
    CellOutcome {
        id: cell.id.clone(),
        run_dir: Some(dir),
        status: outcome.0,
        detail: outcome.1,
        seconds,
    }
}

fn panic_text(panic: &Box<dyn std::any::Any + Send>) -> String {
    if let Some(s) = panic.downcast_ref::<&str>() {
        (*s).to_owned()
    } else if let Some(s) = panic.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".into()
    }
}

/// Where a grid's summary is written: `<run.output_dir of its first cell>/<grid>.grid.json`.
pub fn grid_summary_path(grid: &Grid) -> Result<PathBuf, crate::ExperimentError> {
    let first = grid
        .cells
        .first()
        .ok_or_else(|| crate::ExperimentError::Invalid {
            origin: grid.path.display().to_string(),
            key_path: "experiments".into(),
            message: "the grid has no cells".into(),
        })?;
    let exp = grid.load_cell(first)?;
    Ok(exp
        .resolved
        .output_dir
        .join(format!("{}.grid.json", crate::grid::slug(&grid.spec.name))))
}

fn write_grid_summary(grid: &Grid, outcomes: &[CellOutcome]) {
    let path = match grid_summary_path(grid) {
        Ok(path) => path,
        Err(e) => {
            tracing::warn!("cannot place the grid summary: {e}");
            return;
        }
    };
    let summary = serde_json::json!({
        "grid": grid.spec.name,
        "file": grid.path.display().to_string(),
        "cells": outcomes,
    });
    let written = serde_json::to_string_pretty(&summary)
        .map_err(std::io::Error::other)
        .and_then(|text| write_atomic(&path, text));
    if let Err(e) = written {
        tracing::warn!(path = %path.display(), "cannot write the grid summary: {e}");
    }
}
