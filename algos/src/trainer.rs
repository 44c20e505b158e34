//! The learner interface and the training driver (iterations, logging, checkpoints, progress).

use std::path::{Path, PathBuf};

use indicatif::{ProgressBar, ProgressStyle};
use interplay_core::env::VecMultiAgentEnv;

use crate::error::Result;
use crate::logger::MetricsLogger;
use crate::ppo::{Metrics, Ppo};

/// Anything that learns from a [`VecMultiAgentEnv`] one iteration at a time.
pub trait Algorithm {
    /// Collects experience from `env` and updates the learner once; returns the metrics.
    fn train_iteration(&mut self, env: &mut dyn VecMultiAgentEnv) -> Result<Metrics>;
    /// Completed iterations.
    fn iteration(&self) -> u64;
    /// Writes a checkpoint from which training resumes exactly.
    fn save_checkpoint(&self, path: &Path) -> Result<()>;
}

impl Algorithm for Ppo {
    fn train_iteration(&mut self, env: &mut dyn VecMultiAgentEnv) -> Result<Metrics> {
        Ppo::train_iteration(self, env)
    }
    fn iteration(&self) -> u64 {
        Ppo::iteration(self)
    }
    fn save_checkpoint(&self, path: &Path) -> Result<()> {
        self.save(path)
    }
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
/// iteration's metrics.
pub fn train(
    algo: &mut dyn Algorithm,
    env: &mut dyn VecMultiAgentEnv,
    opts: &TrainOptions,
) -> Result<Metrics> {
    let mut logger = opts
        .run_dir
        .as_deref()
        .map(MetricsLogger::new)
        .transpose()?;
    let ckpt_dir = opts.run_dir.as_ref().map(|d| d.join("checkpoints"));
    if let Some(d) = &ckpt_dir {
        std::fs::create_dir_all(d).map_err(|source| crate::error::AlgoError::Io {
            path: d.clone(),
            source,
        })?;
    }
    let bar = if opts.progress {
        ProgressBar::new(opts.iterations)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} it {elapsed} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_position(algo.iteration());
    let mut last = Metrics::new();
    while algo.iteration() < opts.iterations {
        last = algo.train_iteration(env)?;
        last.extend(env.end_iteration());
        let it = algo.iteration();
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
            algo.save_checkpoint(&d.join(format!("iter_{it:06}.safetensors")))?;
        }
    }
    bar.finish_and_clear();
    Ok(last)
}
