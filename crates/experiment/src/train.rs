//! `interplay train`: references → env → the selected learner (PPO/MAPPO by default) →
//! evaluation, into a run directory.
//!
//! Run directory contents: `config.resolved.yaml`, `config.hash`, `config.paths.json`
//! ([`crate::RUN_PATHS_FILE`]), `metrics.jsonl`,
//! `metrics.csv`, `checkpoints/*.safetensors`, `eval_initial.json`, `eval.json`,
//! `report.md` + `curves.png` (before/after table, per category, learning curve),
//! `videos/<clip>.gif` (final evaluation) and `videos/iter_NNNNNN/` (periodic ones),
//! `status.json`.
//!
//! Resume ([`TrainSettings::resume`]): training continues from the newest valid checkpoint
//! (a corrupt or partial newer one is skipped), with the env's curriculum and sampling state,
//! and metrics rows after that checkpoint are dropped; see `interplay_algos::trainer` for why
//! the continuation is bit-exact.

use std::path::Path;

use interplay_algos::trainer::{TrainOptions, resume_with, train_with};
use interplay_core::env::VecMultiAgentEnv;
use interplay_envs::{EvalReport, InteractionEnv};
use serde_json::{Value, json};

use crate::LoadedExperiment;
pub use crate::data::{build_env, references};
use crate::eval::{
    Evaluation, InitialEval, VideoOptions, VideoRecorder, eval_json, summary_metrics,
};
use crate::learner::{Learner, LearnerInit, learner_kind};
use crate::run::{
    OpenRun, RunLock, RunState, RunStatus, Runner, RunnerError, open_run, write_status,
};

/// How [`train_experiment_with`] runs.
#[derive(Debug, Clone, Default)]
pub struct TrainSettings {
    /// Show a progress bar.
    pub progress: bool,
    /// Continue from the run directory's newest valid checkpoint (a fresh start if none).
    pub resume: bool,
}

/// Trains one experiment into `run_dir` and evaluates the final policy; returns the summary.
pub fn train_experiment(
    exp: &LoadedExperiment,
    run_dir: &Path,
    progress: bool,
) -> Result<Value, RunnerError> {
    let settings = TrainSettings {
        progress,
        resume: false,
    };
    train_experiment_with(exp, run_dir, &settings)
}

/// Trains `experiment` into `dir` under the run-directory rules (`docs/reliability.md`):
/// [`open_run`] (the lock; an existing run refused, replaced with `how.force` or continued
/// with `how.resume`), `status.json` as a grid cell writes it (`running`, then `completed` or
/// `failed`), then [`train_experiment_with`]. The one way `interplay train` and Python's
/// `train()` start a run; call it in a pool of [`clamp_threads`]`(run.threads)` threads.
/// Returns the summary and the lock, which keeps other writers out until it is dropped.
///
/// [`clamp_threads`]: crate::run::clamp_threads
pub fn train_run(
    experiment: &LoadedExperiment,
    dir: &Path,
    how: OpenRun,
    progress: bool,
) -> Result<(Value, RunLock), RunnerError> {
    let lock = open_run(experiment, dir, how)?;
    let start = std::time::Instant::now();
    let status = |state| RunStatus {
        config_hash: experiment.config.hash(),
        seconds: start.elapsed().as_secs_f64(),
        state,
    };
    let cannot = |e: std::io::Error| format!("{}: cannot write status.json: {e}", dir.display());
    write_status(dir, &status(RunState::Running)).map_err(cannot)?;
    let settings = TrainSettings {
        progress,
        resume: how.resume,
    };
    let result = train_experiment_with(experiment, dir, &settings);
    let state = match &result {
        Ok(summary) => RunState::Completed {
            summary: summary.clone(),
        },
        Err(e) => RunState::Failed {
            error: e.to_string(),
        },
    };
    let written = write_status(dir, &status(state));
    let summary = result?;
    written.map_err(cannot)?;
    Ok((summary, lock))
}

/// [`train_experiment`] with resume.
pub fn train_experiment_with(
    exp: &LoadedExperiment,
    run_dir: &Path,
    settings: &TrainSettings,
) -> Result<Value, RunnerError> {
    let run = &exp.experiment.run;
    let mut env = build_env(exp, run.n_envs, false)?;
    let mut eval_env = build_env(exp, 1, true)?;
    // Built before training so that a held-out clip that cannot be retargeted fails the run
    // at once, not after hours of training.
    let mut test_env = match crate::data::held_out(exp)? {
        Some(test) => Some(build_env(&test, 1, true)?),
        None => None,
    };
    let seed = run.seeds.first().copied().unwrap_or(0);
    let mut learner = start_learner(exp, run_dir, &mut env, seed, settings.resume)?;
    let opts = TrainOptions {
        iterations: run.iterations,
        run_dir: Some(run_dir.to_owned()),
        checkpoint_every: run.checkpoint_every,
        progress: settings.progress,
    };
    let videos = |sub: Option<String>| {
        run.eval_video.then(|| VideoRecorder {
            dir: sub.map_or_else(
                || run_dir.join("videos"),
                |s| run_dir.join("videos").join(s),
            ),
            options: VideoOptions::default(),
        })
    };
    let before = initial_eval(
        learner.as_ref(),
        &mut eval_env,
        run_dir,
        seed,
        run.eval_episodes,
        videos(Some("initial".into())).as_ref(),
    )?;
    let every = run.eval_every;
    let mut hook = |p: &(dyn Learner + 'static), it: u64, m: &mut interplay_algos::ppo::Metrics| {
        if every == 0 || !it.is_multiple_of(every) || it >= run.iterations {
            return Ok::<(), RunnerError>(());
        }
        let rec = videos(Some(format!("iter_{it:06}")));
        let ev = crate::eval::evaluate(p, &mut eval_env, seed, run.eval_episodes, rec.as_ref())?;
        m.extend(summary_metrics("eval/", &ev.report.all));
        Ok(())
    };
    let last = train_with(learner.as_mut(), &mut env, &opts, &mut hook)?;
    let rec = videos(None);
    let after = crate::eval::evaluate(
        learner.as_ref(),
        &mut eval_env,
        seed,
        run.eval_episodes,
        rec.as_ref(),
    )?;
    write_json(
        &run_dir.join("eval.json"),
        &eval_json(Some(&before), &after, run_dir),
    )?;
    // The same final policy on the held-out clips (`data.test_clips`), without videos.
    let test = match test_env.as_mut() {
        Some(env) => {
            let ev = crate::eval::evaluate(learner.as_ref(), env, seed, run.eval_episodes, None)?;
            write_json(
                &run_dir.join("test_eval.json"),
                &eval_json(None, &ev, run_dir),
            )?;
            Some(ev.report.all)
        }
        None => None,
    };
    let report = interplay_report::write_run_report(run_dir, &exp.experiment.name)
        .map_err(|e| format!("cannot write the report in {}: {e}", run_dir.display()))?;
    let mut summary = json!({
        "learner": exp.experiment.learner.name,
        "iterations": learner.iteration(),
        "env_steps": learner.env_steps(),
        "final_episodic_return": last.get("charts/episodic_return"),
        "eval": after.report.all,
        "eval_initial": before.report.all,
        "videos": after.videos.len(),
        "report": report.markdown,
    });
    if let (Some(test), Some(obj)) = (test, summary.as_object_mut()) {
        obj.insert("test".into(), serde_json::to_value(test)?);
    }
    Ok(summary)
}

/// A fresh learner, or (resume) the one of the newest valid checkpoint: its env schedule
/// state restored and its episodes restarted exactly as the uninterrupted run's were.
fn start_learner(
    exp: &LoadedExperiment,
    run_dir: &Path,
    env: &mut InteractionEnv,
    seed: u64,
    resume: bool,
) -> Result<Box<dyn Learner>, RunnerError> {
    if resume
        && let Some(r) = resume_with(run_dir, env, |path, spec| load_learner(exp, path, spec))?
    {
        tracing::info!(
            checkpoint = %r.checkpoint.display(),
            iteration = r.learner.iteration(),
            "resuming"
        );
        return Ok(r.learner);
    }
    new_learner(exp, env.spec(), seed)
}

/// A fresh learner of the experiment's `learner.name` for envs shaped like `spec`.
pub fn new_learner(
    exp: &LoadedExperiment,
    spec: &interplay_core::env::EnvSpec,
    seed: u64,
) -> Result<Box<dyn Learner>, RunnerError> {
    let kind = learner_kind(&exp.experiment.learner.name)?;
    let params = exp.experiment.learner.params();
    let init = LearnerInit {
        experiment: &exp.experiment,
        params: &params,
        spec,
        seed,
    };
    (kind.create)(&init)
}

/// Continues training from checkpoint `path` of the experiment's learner on `env`: the env's
/// schedule state is restored and its episodes restarted as the uninterrupted run's were.
pub fn resume_learner(
    exp: &LoadedExperiment,
    path: &Path,
    env: &mut dyn VecMultiAgentEnv,
) -> Result<Box<dyn Learner>, RunnerError> {
    let (mut learner, schedule) = load_learner(exp, path, env.spec())?;
    if !schedule.is_empty() {
        env.set_schedule_state(&schedule)
            .map_err(|e| format!("{}: {e}", path.display()))?;
    }
    learner.restart_episodes(env)?;
    Ok(learner)
}

/// Loads checkpoint `path`, which must be of the experiment's learner, with its schedule state.
fn load_learner(
    exp: &LoadedExperiment,
    path: &Path,
    spec: &interplay_core::env::EnvSpec,
) -> Result<(Box<dyn Learner>, Vec<f64>), RunnerError> {
    let name = &exp.experiment.learner.name;
    let saved_by = interplay_algos::checkpoint::learner_of(path)?;
    if &saved_by != name {
        return Err(format!(
            "{}: written by learner `{saved_by}`, but the experiment selects `{name}`",
            path.display()
        )
        .into());
    }
    let loaded = (learner_kind(name)?.load)(path, spec)?;
    Ok((loaded.learner, loaded.env_schedule))
}

/// The evaluation before training (with its videos under `videos/initial/`, so the untrained
/// policy's rollout can be watched); a resumed run reuses the one its first start wrote.
fn initial_eval(
    learner: &dyn Learner,
    env: &mut InteractionEnv,
    run_dir: &Path,
    seed: u64,
    episodes: usize,
    videos: Option<&VideoRecorder>,
) -> Result<InitialEval, RunnerError> {
    let path = run_dir.join("eval_initial.json");
    if learner.iteration() > 0
        && let Ok(text) = std::fs::read_to_string(&path)
        && let Ok(stored) = serde_json::from_str::<StoredReport>(&text)
    {
        return Ok(InitialEval {
            outcomes: stored.episodes.clone(),
            report: stored.into_report(),
        });
    }
    let ev = crate::eval::evaluate(learner, env, seed, episodes, videos)?;
    write_json(
        &path,
        &json!({
            "all": ev.report.all,
            "per_category": ev.report.per_category,
            "episodes": ev.outcomes,
        }),
    )?;
    Ok(InitialEval {
        report: ev.report,
        outcomes: ev.outcomes,
    })
}

/// `eval_initial.json` read back.
#[derive(serde::Deserialize)]
struct StoredReport {
    all: StoredSummary,
    per_category: std::collections::BTreeMap<String, StoredSummary>,
    #[serde(default)]
    episodes: Vec<interplay_envs::EpisodeOutcome>,
}

#[derive(serde::Deserialize)]
struct StoredSummary {
    episodes: usize,
    success_rate: f64,
    robot_success_rate: f64,
    g_mpjpe_mm: f64,
    mpjpe_mm: f64,
    acc_mm_per_frame2: f64,
    vel_mm_per_frame: f64,
    contact_f1: Option<f64>,
}

impl StoredSummary {
    fn into_summary(self) -> interplay_envs::EvalSummary {
        interplay_envs::EvalSummary {
            episodes: self.episodes,
            success_rate: self.success_rate,
            robot_success_rate: self.robot_success_rate,
            g_mpjpe_mm: self.g_mpjpe_mm,
            mpjpe_mm: self.mpjpe_mm,
            acc_mm_per_frame2: self.acc_mm_per_frame2,
            vel_mm_per_frame: self.vel_mm_per_frame,
            contact_f1: self.contact_f1,
        }
    }
}

impl StoredReport {
    fn into_report(self) -> EvalReport {
        EvalReport {
            all: self.all.into_summary(),
            per_category: self
                .per_category
                .into_iter()
                .map(|(k, v)| (k, v.into_summary()))
                .collect(),
        }
    }
}

/// Writes pretty JSON atomically; the error names the file (e.g. a full disk).
pub fn write_json(path: &Path, value: &Value) -> Result<(), RunnerError> {
    let text = serde_json::to_string_pretty(value)?;
    interplay_core::io::write_atomic(path, text)
        .map_err(|e| format!("cannot write {}: {e}", path.display()).into())
}

/// Rolls out the deterministic policy until `episodes` episodes have finished in total (no
/// videos); see [`crate::eval::evaluate`].
pub fn evaluate(
    learner: &dyn Learner,
    env: &mut InteractionEnv,
    seed: u64,
    episodes: usize,
) -> Result<EvalReport, RunnerError> {
    Ok(crate::eval::evaluate(learner, env, seed, episodes, None)?.report)
}

/// An evaluation with videos, for callers that want both.
pub fn evaluate_with_videos(
    learner: &dyn Learner,
    env: &mut InteractionEnv,
    seed: u64,
    episodes: usize,
    videos: &VideoRecorder,
) -> Result<Evaluation, RunnerError> {
    crate::eval::evaluate(learner, env, seed, episodes, Some(videos))
}

/// The grid runner that trains each cell.
#[derive(Debug, Default)]
pub struct TrainRunner;

impl TrainRunner {
    fn train(
        exp: &LoadedExperiment,
        run_dir: &Path,
        threads: usize,
        resume: bool,
    ) -> Result<Value, RunnerError> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads.max(1))
            .build()
            .map_err(RunnerError::other)?;
        let settings = TrainSettings {
            progress: false,
            resume,
        };
        pool.install(|| train_experiment_with(exp, run_dir, &settings))
    }
}

impl Runner for TrainRunner {
    fn run(
        &self,
        exp: &LoadedExperiment,
        run_dir: &Path,
        threads: usize,
    ) -> Result<Value, RunnerError> {
        Self::train(exp, run_dir, threads, false)
    }

    fn resume(
        &self,
        exp: &LoadedExperiment,
        run_dir: &Path,
        threads: usize,
    ) -> Result<Value, RunnerError> {
        Self::train(exp, run_dir, threads, true)
    }
}
