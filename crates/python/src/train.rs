//! Training, evaluation and grids from Python: whole runs (`train`, `evaluate_run`,
//! `grid_local`), grid expansion for external schedulers (`grid_cells`), and a `Trainer`
//! stepped one iteration at a time (what a Ray Tune trial drives).

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use interplay_algos::trainer::Algorithm;
use interplay_core::env::VecMultiAgentEnv;
use interplay_envs::InteractionEnv;
use interplay_experiment::learner::{Learner, load_for_eval};
use interplay_experiment::run::{OpenRun, clamp_threads, run_dir_for};
use interplay_experiment::train::{build_env, evaluate, new_learner, resume_learner, train_run};
use interplay_experiment::{GridOptions, LoadedExperiment, load_grid, run_grid};
use pyo3::prelude::*;
use serde_json::{Value, json};

use crate::errors;
use crate::vecenv::load_experiment;

/// A rayon pool of `threads` workers (0: every core; more than the cores are clamped to them).
fn pool(threads: usize) -> PyResult<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(clamp_threads(threads))
        .build()
        .map_err(errors::train)
}

fn to_json(v: &Value) -> PyResult<String> {
    serde_json::to_string(v).map_err(errors::train)
}

/// Trains the experiment at `path` into `<run.output_dir>/<name>/<run_id>` (default
/// `seed<first seed>`) under the run-directory rules of `interplay train`: a directory that
/// holds a run is refused unless `resume` (continue it) or `force` (replace it; with `resume`,
/// continue it although its config changed). Returns a JSON object with `run_dir` and the
/// run's summary.
#[pyfunction]
#[pyo3(signature = (path, overrides = Vec::new(), run_id = None, resume = false, force = false))]
pub fn train(
    py: Python<'_>,
    path: PathBuf,
    overrides: Vec<String>,
    run_id: Option<String>,
    resume: bool,
    force: bool,
) -> PyResult<String> {
    let exp = load_experiment(&path, &overrides)?;
    let dir = run_dir_for(&exp, run_id.as_deref()).map_err(errors::config)?;
    let pool = pool(exp.experiment.run.threads)?;
    let how = OpenRun { resume, force };
    let (summary, _lock) = py
        .detach(|| pool.install(|| train_run(&exp, &dir, how, false)))
        .map_err(errors::train)?;
    to_json(&json!({"run_dir": dir, "summary": summary}))
}

/// `episodes`, or the experiment's `run.eval_episodes`; 0 is an error as in `interplay eval`
/// (it was silently raised to 1).
fn eval_episodes(episodes: Option<usize>, exp: &LoadedExperiment) -> PyResult<usize> {
    match episodes {
        Some(0) => Err(errors::config(
            "episodes must be >= 1 (an evaluation of no episodes has no success rate)",
        )),
        Some(n) => Ok(n),
        None => Ok(exp.experiment.run.eval_episodes),
    }
}

/// The newest valid `checkpoints/iter_*.safetensors` of a run directory (corrupt or partial
/// newer files are skipped, as a resumed run does).
fn latest_checkpoint(run: &Path) -> PyResult<PathBuf> {
    let dir = run.join("checkpoints");
    let (found, rejected) = interplay_algos::checkpoint::latest_valid(&dir);
    found.map(|(p, _)| p).ok_or_else(|| {
        let why: Vec<String> = rejected.iter().map(ToString::to_string).collect();
        errors::train(format!(
            "{}: no valid iter_*.safetensors checkpoint{}",
            dir.display(),
            if why.is_empty() {
                String::new()
            } else {
                format!(" ({})", why.join("; "))
            }
        ))
    })
}

/// Evaluates a trained run: loads `<run>/config.resolved.yaml` and a checkpoint (default: the
/// newest), rolls out the deterministic policy for `episodes` episodes (default
/// `run.eval_episodes`) on the evaluation protocol; returns the report as JSON.
#[pyfunction]
#[pyo3(signature = (run, episodes = None, checkpoint = None, overrides = Vec::new()))]
pub fn evaluate_run(
    py: Python<'_>,
    run: PathBuf,
    episodes: Option<usize>,
    checkpoint: Option<PathBuf>,
    overrides: Vec<String>,
) -> PyResult<String> {
    let exp = interplay_experiment::load_run(&run, &overrides).map_err(errors::config)?;
    let ckpt = match checkpoint {
        Some(c) => c,
        None => latest_checkpoint(&run)?,
    };
    let seed = exp.experiment.run.seeds.first().copied().unwrap_or(0);
    let episodes = eval_episodes(episodes, &exp)?;
    let pool = pool(exp.experiment.run.threads)?;
    let report = py
        .detach(|| {
            pool.install(|| -> Result<Value, String> {
                let mut env = build_env(&exp, 1, true).map_err(|e| e.to_string())?;
                let policy = load_for_eval(&ckpt, env.spec()).map_err(|e| e.to_string())?;
                let r = evaluate(policy.as_ref(), &mut env, seed, episodes)
                    .map_err(|e| e.to_string())?;
                Ok(json!({
                    "checkpoint": ckpt,
                    "iteration": policy.iteration(),
                    "episodes": episodes,
                    "all": r.all,
                    "per_category": r.per_category,
                }))
            })
        })
        .map_err(errors::train)?;
    to_json(&report)
}

/// Loads a grid file (`overrides`: keys of the grid file) and puts `cell_overrides` before
/// every cell's own overrides (so the grid's `set`, its axes and the seed still win): the
/// user locations of a bundled grid's runs. A relative `run.output_dir` that the grid itself
/// sets (the small-scale table grids' `runs/reproduction-small`, relative to a checkout's
/// root) is taken relative to the user data folder, the parent of the user location's
/// `runs`, instead of the working directory.
fn load_grid_with(
    path: &Path,
    overrides: &[String],
    cell_overrides: &[String],
) -> PyResult<interplay_experiment::Grid> {
    let mut grid = load_grid(path, overrides).map_err(errors::config)?;
    let user_root = cell_overrides
        .iter()
        .filter_map(|o| output_dir_of(o))
        .next_back()
        .map(|runs| runs.parent().map_or(runs.clone(), Path::to_path_buf));
    for cell in &mut grid.cells {
        let own = std::mem::take(&mut cell.overrides);
        let own = own
            .into_iter()
            .map(|o| match (&user_root, output_dir_of(&o)) {
                (Some(root), Some(dir)) if dir.is_relative() => {
                    let joined = root.join(dir).display().to_string();
                    format!("run.output_dir={}", Value::String(joined))
                }
                _ => o,
            });
        cell.overrides = cell_overrides.iter().cloned().chain(own).collect();
    }
    Ok(grid)
}

/// The folder a `run.output_dir=...` override sets, if it is one.
fn output_dir_of(text: &str) -> Option<PathBuf> {
    let o = interplay_core::config::Override::parse(text).ok()?;
    (o.path == "run.output_dir")
        .then(|| o.value.as_str().map(PathBuf::from))
        .flatten()
}

/// Runs a grid file on local workers (the Rust scheduler: resume, failure isolation);
/// returns the cell outcomes as a JSON list.
#[pyfunction]
#[pyo3(signature = (path, overrides = Vec::new(), workers = 1, threads = 0, force = false, cell_overrides = Vec::new()))]
pub fn grid_local(
    py: Python<'_>,
    path: PathBuf,
    overrides: Vec<String>,
    workers: usize,
    threads: usize,
    force: bool,
    cell_overrides: Vec<String>,
) -> PyResult<String> {
    let grid = load_grid_with(&path, &overrides, &cell_overrides)?;
    let options = GridOptions {
        workers,
        threads,
        force,
    };
    let outcomes = py.detach(|| run_grid(&grid, &interplay_benchmark::BenchmarkRunner, &options));
    to_json(&serde_json::to_value(&outcomes).map_err(errors::train)?)
}

/// Expands a grid file into its cells (JSON `{name, set, cells: [{id, experiment, overrides,
/// seed, axis_values}]}`), for schedulers outside Rust such as Ray Tune.
#[pyfunction]
#[pyo3(signature = (path, overrides = Vec::new(), cell_overrides = Vec::new()))]
pub fn grid_cells(
    path: PathBuf,
    overrides: Vec<String>,
    cell_overrides: Vec<String>,
) -> PyResult<String> {
    let grid = load_grid_with(&path, &overrides, &cell_overrides)?;
    let cells: Vec<Value> = grid
        .cells
        .iter()
        .map(|c| {
            json!({
                "id": c.id,
                "experiment": c.experiment,
                "overrides": c.overrides,
                "seed": c.seed,
                "axis_values": c.axis_values.iter().map(|(k, v)| json!([k, v])).collect::<Vec<_>>(),
            })
        })
        .collect();
    to_json(&json!({"name": grid.spec.name, "set": grid.spec.set, "cells": cells}))
}

struct TrainerState {
    learner: Box<dyn Learner>,
    env: InteractionEnv,
    eval_env: InteractionEnv,
}

/// The experiment's learner (`learner.name`: PPO/MAPPO by default) on one experiment, one
/// iteration per call (GIL released), with checkpoints that
/// resume exactly: like the Rust trainer, `save` restarts the training episodes from a seed of
/// the iteration and stores the env's schedule state, and loading restarts them the same way.
#[pyclass(module = "interplay._core", name = "Trainer")]
pub struct Trainer {
    state: Mutex<TrainerState>,
    exp: LoadedExperiment,
    pool: rayon::ThreadPool,
    seed: u64,
}

impl Trainer {
    fn state(&mut self) -> &mut TrainerState {
        self.state.get_mut().unwrap_or_else(|p| p.into_inner())
    }
}

#[pymethods]
impl Trainer {
    /// Builds the learner and envs of the experiment at `path`; `threads` (default
    /// `run.threads`, 0 = every core) sizes this trainer's own rayon pool; `checkpoint`
    /// resumes from a file written by `save`.
    #[new]
    #[pyo3(signature = (path, overrides = Vec::new(), threads = None, checkpoint = None))]
    fn new(
        py: Python<'_>,
        path: PathBuf,
        overrides: Vec<String>,
        threads: Option<usize>,
        checkpoint: Option<PathBuf>,
    ) -> PyResult<Self> {
        let exp = load_experiment(&path, &overrides)?;
        let pool = pool(threads.unwrap_or(exp.experiment.run.threads))?;
        let seed = exp.experiment.run.seeds.first().copied().unwrap_or(0);
        let state = py.detach(|| {
            pool.install(|| -> Result<TrainerState, String> {
                let s = |e: &dyn std::fmt::Display| e.to_string();
                let mut env =
                    build_env(&exp, exp.experiment.run.n_envs, false).map_err(|e| s(&e))?;
                let eval_env = build_env(&exp, 1, true).map_err(|e| s(&e))?;
                let learner = match &checkpoint {
                    Some(c) => resume_learner(&exp, c, &mut env).map_err(|e| s(&e))?,
                    None => new_learner(&exp, env.spec(), seed).map_err(|e| s(&e))?,
                };
                Ok(TrainerState {
                    learner,
                    env,
                    eval_env,
                })
            })
        });
        let state = state.map_err(errors::train)?;
        Ok(Trainer {
            state: Mutex::new(state),
            exp,
            pool,
            seed,
        })
    }

    /// Completed iterations.
    #[getter]
    fn iteration(&mut self) -> u64 {
        self.state().learner.iteration()
    }

    /// Env steps collected so far.
    #[getter]
    fn env_steps(&mut self) -> u64 {
        self.state().learner.env_steps()
    }

    /// `run.iterations` of the experiment.
    #[getter]
    fn iterations(&self) -> u64 {
        self.exp.experiment.run.iterations
    }

    /// One iteration of the learner (PPO: rollout + update), then the env's schedule step;
    /// returns the metrics (PPO: CleanRL names) as a dict of floats.
    fn train_iteration(
        &mut self,
        py: Python<'_>,
    ) -> PyResult<std::collections::BTreeMap<String, f64>> {
        let pool = &self.pool;
        let st = self.state.get_mut().unwrap_or_else(|p| p.into_inner());
        py.detach(|| {
            pool.install(|| {
                let mut m = st.learner.train_iteration(&mut st.env)?;
                m.extend(st.env.end_iteration());
                Ok::<_, interplay_algos::error::AlgoError>(m)
            })
        })
        .map_err(errors::train)
    }

    /// Restarts the training episodes (as the Rust trainer does at a checkpoint) and writes a
    /// checkpoint with the env's schedule state to `path` (atomically).
    fn save(&mut self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        let pool = &self.pool;
        let st = self.state.get_mut().unwrap_or_else(|p| p.into_inner());
        py.detach(|| {
            pool.install(|| -> Result<(), String> {
                if let Some(dir) = path.parent() {
                    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
                }
                st.learner
                    .restart_episodes(&mut st.env)
                    .map_err(|e| e.to_string())?;
                let schedule = st.env.schedule_state();
                st.learner
                    .save_checkpoint(&path, &schedule)
                    .map_err(|e| e.to_string())
            })
        })
        .map_err(errors::train)
    }

    /// Deterministic-policy evaluation over `episodes` episodes (default
    /// `run.eval_episodes`); returns the report as JSON.
    #[pyo3(signature = (episodes = None))]
    fn evaluate(&mut self, py: Python<'_>, episodes: Option<usize>) -> PyResult<String> {
        let episodes = eval_episodes(episodes, &self.exp)?;
        let (pool, seed) = (&self.pool, self.seed);
        let st = self.state.get_mut().unwrap_or_else(|p| p.into_inner());
        // Moved in as `&mut` (Send for a Send learner; a shared borrow would need Sync).
        let (learner, env) = (&mut st.learner, &mut st.eval_env);
        let report = py
            .detach(move || pool.install(move || evaluate(learner.as_ref(), env, seed, episodes)))
            .map_err(errors::train)?;
        to_json(&json!({"all": report.all, "per_category": report.per_category}))
    }
}
