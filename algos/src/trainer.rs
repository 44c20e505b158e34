//! The learner interface and the training driver (iterations, logging, checkpoints, progress,
//! resume).
//!
//! Exact resume: at every periodic checkpoint the driver ends all episodes and resets the env
//! with a seed derived from the learner's seed and iteration ([`restart_seed`]), then saves.
//! The rollout's unfinished episodes are bootstrapped by the critic like time-limit
//! truncations, so this costs nothing in correctness. A resumed run loads the checkpoint,
//! restores the env's schedule state and performs the same reset, so its env is in exactly the
//! state the uninterrupted run had (the env's physics state is not saved; it does not need to
//! be).

use std::path::{Path, PathBuf};

use indicatif::{ProgressBar, ProgressStyle};
use interplay_core::env::{EnvSpec, StepOutput, VecMultiAgentEnv};

use crate::error::{AlgoError, Result};
use crate::logger::MetricsLogger;
use crate::ppo::{Metrics, Ppo};

/// Anything that learns from a [`VecMultiAgentEnv`] one iteration at a time.
pub trait Algorithm {
    /// Collects experience from `env` and updates the learner once; returns the metrics.
    fn train_iteration(&mut self, env: &mut dyn VecMultiAgentEnv) -> Result<Metrics>;
    /// Completed iterations.
    fn iteration(&self) -> u64;
    /// Writes a checkpoint from which training resumes exactly, with the env's schedule state.
    fn save_checkpoint(&self, path: &Path, env_schedule: &[f64]) -> Result<()>;
    /// Ends every episode: resets `env` with [`restart_seed`] of the current iteration and
    /// continues the next rollout from there.
    fn restart_episodes(&mut self, env: &mut dyn VecMultiAgentEnv) -> Result<()>;
}

impl Algorithm for Ppo {
    fn train_iteration(&mut self, env: &mut dyn VecMultiAgentEnv) -> Result<Metrics> {
        Ppo::train_iteration(self, env)
    }
    fn iteration(&self) -> u64 {
        Ppo::iteration(self)
    }
    fn save_checkpoint(&self, path: &Path, env_schedule: &[f64]) -> Result<()> {
        self.save_with_schedule(path, env_schedule)
    }
    fn restart_episodes(&mut self, env: &mut dyn VecMultiAgentEnv) -> Result<()> {
        let mut out = StepOutput::new(env.spec());
        env.reset(restart_seed(self.cfg.seed, self.iteration), &mut out)?;
        self.last = Some(out);
        Ok(())
    }
}

/// The env seed of the episode restart after iteration `iteration` (a SplitMix64 step, so
/// nearby iterations get unrelated seeds).
pub fn restart_seed(seed: u64, iteration: u64) -> u64 {
    let mut z = seed ^ iteration.wrapping_mul(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Options of [`train`].
#[derive(Debug, Clone)]
pub struct TrainOptions {
    /// Stop once the learner has completed this many iterations.
    pub iterations: u64,
    /// Run directory: `metrics.jsonl`, `metrics.csv`, `checkpoints/` (nothing written if `None`).
    pub run_dir: Option<PathBuf>,
    /// Save `checkpoints/iter_{n:06}.safetensors` every this many iterations (0: only at the end).
    pub checkpoint_every: u64,
    /// Show a progress bar (hidden automatically when stderr is not a terminal).
    pub progress: bool,
}

/// Trains `algo` on `env` up to `opts.iterations`, logging and checkpointing; returns the last
/// iteration's metrics. Metrics rows after the learner's current iteration (left by a killed
/// run) are dropped first, so a resumed run never logs an iteration twice.
pub fn train(
    algo: &mut dyn Algorithm,
    env: &mut dyn VecMultiAgentEnv,
    opts: &TrainOptions,
) -> Result<Metrics> {
    train_with(algo, env, opts, &mut |_, _, _| Ok::<(), AlgoError>(()))
}

/// [`train`] with a hook called after every iteration, before its metrics are logged (e.g. a
/// periodic evaluation adding `eval/*` entries to the row).
pub fn train_with<A, E>(
    algo: &mut A,
    env: &mut dyn VecMultiAgentEnv,
    opts: &TrainOptions,
    hook: &mut dyn FnMut(&A, u64, &mut Metrics) -> std::result::Result<(), E>,
) -> std::result::Result<Metrics, E>
where
    A: Algorithm + ?Sized,
    E: From<AlgoError>,
{
    let mut logger = opts
        .run_dir
        .as_deref()
        .map(|d| MetricsLogger::resume(d, algo.iteration()))
        .transpose()?;
    let ckpt_dir = opts.run_dir.as_ref().map(|d| d.join("checkpoints"));
    if let Some(d) = &ckpt_dir {
        std::fs::create_dir_all(d).map_err(|source| AlgoError::Io {
            path: d.clone(),
            source,
        })?;
    }
    let bar = progress_bar(opts);
    bar.set_position(algo.iteration());
    let mut last = Metrics::new();
    while algo.iteration() < opts.iterations {
        last = algo.train_iteration(env)?;
        last.extend(env.end_iteration());
        let it = algo.iteration();
        hook(algo, it, &mut last)?;
        if let Some(l) = logger.as_mut() {
            l.log(it, &last)?;
        }
        if let Some(r) = last.get("charts/episodic_return") {
            bar.set_message(format!("return {r:.1}"));
        }
        bar.set_position(it);
        let periodic = opts.checkpoint_every > 0 && it.is_multiple_of(opts.checkpoint_every);
        if let Some(d) = &ckpt_dir
            && (periodic || it == opts.iterations)
        {
            if periodic && it < opts.iterations {
                algo.restart_episodes(env)?;
            }
            let path = d.join(format!("iter_{it:06}.safetensors"));
            algo.save_checkpoint(&path, &env.schedule_state())?;
        }
    }
    bar.finish_and_clear();
    Ok(last)
}

fn progress_bar(opts: &TrainOptions) -> ProgressBar {
    let bar = if opts.progress {
        ProgressBar::new(opts.iterations)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} it {elapsed} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

impl<T: Algorithm + ?Sized> Algorithm for Box<T> {
    fn train_iteration(&mut self, env: &mut dyn VecMultiAgentEnv) -> Result<Metrics> {
        (**self).train_iteration(env)
    }
    fn iteration(&self) -> u64 {
        (**self).iteration()
    }
    fn save_checkpoint(&self, path: &Path, env_schedule: &[f64]) -> Result<()> {
        (**self).save_checkpoint(path, env_schedule)
    }
    fn restart_episodes(&mut self, env: &mut dyn VecMultiAgentEnv) -> Result<()> {
        (**self).restart_episodes(env)
    }
}

/// Where a resumed run continues from.
pub struct Resumed<A> {
    /// The learner as of the checkpoint, its env reset as the uninterrupted run's was.
    pub learner: A,
    /// The checkpoint used.
    pub checkpoint: PathBuf,
    /// Newer checkpoints that were rejected (corrupt, partial), with the reason.
    pub rejected: Vec<AlgoError>,
}

/// Loads the newest valid checkpoint of `run_dir/checkpoints` with `load` (falling back past
/// corrupt or partial ones), restores `env`'s schedule state from what `load` returns and
/// restarts its episodes exactly as the uninterrupted run did after that checkpoint.
/// `Ok(None)`: nothing to resume from.
pub fn resume_with<A, E>(
    run_dir: &Path,
    env: &mut dyn VecMultiAgentEnv,
    load: impl FnOnce(&Path, &EnvSpec) -> std::result::Result<(A, Vec<f64>), E>,
) -> std::result::Result<Option<Resumed<A>>, E>
where
    A: Algorithm,
    E: From<AlgoError>,
{
    let (found, rejected) = crate::checkpoint::latest_valid(&run_dir.join("checkpoints"));
    for r in &rejected {
        tracing::warn!("skipping checkpoint: {r}");
    }
    let Some((checkpoint, _)) = found else {
        return Ok(None);
    };
    let (mut learner, schedule) = load(&checkpoint, env.spec())?;
    if !schedule.is_empty() {
        env.set_schedule_state(&schedule).map_err(AlgoError::from)?;
    }
    learner.restart_episodes(env)?;
    Ok(Some(Resumed {
        learner,
        checkpoint,
        rejected,
    }))
}

/// [`resume_with`] for PPO.
pub fn resume_ppo(
    run_dir: &Path,
    env: &mut dyn VecMultiAgentEnv,
    device: &candle_core::Device,
) -> Result<Option<Resumed<Ppo>>> {
    resume_with(run_dir, env, |path, spec| {
        Ppo::load_with_schedule(path, spec, device)
    })
}
