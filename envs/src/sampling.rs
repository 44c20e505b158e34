//! Reference-state initialization: which clip and which phase an episode starts from.
//!
//! - `uniform`: a uniform frame of the clip;
//! - `adaptive`: BeyondMimic's failure-driven sampling. Each clip is split into `bin_s` bins;
//!   terminations (failures) add to the current bin's counter; after every env step each bin's
//!   failure level is smoothed `f ← α·count + (1−α)·f` (EMA, α = 0.001) and counters are
//!   cleared; a bin is drawn with `p ∝ f + uniform_ratio / bins`, then a uniform frame in it;
//! - `start`: frame 0 (evaluation).
//!
//! Clips are drawn uniformly (`random`) or in turn (`round_robin`: env e's n-th episode plays
//! clip `(e + n · n_envs) mod n_clips`, for evaluation).

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::error::{EnvsError, Result};

/// Phase sampling mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PhaseSampling {
    /// Uniform over frames.
    Uniform,
    /// BeyondMimic adaptive sampling by failure bins.
    Adaptive,
    /// Always frame 0.
    Start,
}

/// Clip order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ClipOrder {
    /// Uniform at random.
    Random,
    /// Deterministic round robin over clips.
    RoundRobin,
}

/// Reset settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ResetConfig {
    /// Phase sampling.
    pub sampling: PhaseSampling,
    /// Clip order.
    pub clip_order: ClipOrder,
    /// Adaptive-sampling bin length (s); BeyondMimic 1.
    pub bin_s: f64,
    /// EMA factor of the failure levels; BeyondMimic 0.001.
    pub ema_alpha: f64,
    /// Uniform share of the bin distribution; BeyondMimic 0.1.
    pub uniform_ratio: f64,
    /// Uniform noise (± rad) added to the reference joint positions at reset; 0 = exact RSI.
    pub joint_pos_noise: f64,
}

impl Default for ResetConfig {
    fn default() -> Self {
        ResetConfig {
            sampling: PhaseSampling::Adaptive,
            clip_order: ClipOrder::Random,
            bin_s: 1.0,
            ema_alpha: 0.001,
            uniform_ratio: 0.1,
            joint_pos_noise: 0.0,
        }
    }
}

impl ResetConfig {
    /// Checks ranges.
    pub fn validate(&self) -> Result<()> {
        let bad = |k: &str, m: &str| Err(EnvsError::config(format!("reset.{k}"), m));
        if !(self.bin_s.is_finite() && self.bin_s > 0.0) {
            return bad("bin_s", "must be finite and > 0");
        }
        if !(self.ema_alpha > 0.0 && self.ema_alpha <= 1.0) {
            return bad("ema_alpha", "must be in (0, 1]");
        }
        if !(self.uniform_ratio.is_finite() && self.uniform_ratio >= 0.0) {
            return bad("uniform_ratio", "must be finite and >= 0");
        }
        if !(self.joint_pos_noise.is_finite() && self.joint_pos_noise >= 0.0) {
            return bad("joint_pos_noise", "must be finite and >= 0");
        }
        Ok(())
    }
}

/// Failure statistics of one clip.
#[derive(Clone, Debug, PartialEq)]
pub struct ClipBins {
    /// Frames per bin.
    pub frames_per_bin: usize,
    /// Number of frames of the clip.
    pub frames: usize,
    /// Smoothed failure level per bin.
    pub failed: Vec<f64>,
    /// Failures counted since the last smoothing.
    pub current: Vec<f64>,
}

impl ClipBins {
    /// Bins of `bin_s` seconds over `frames` frames at period `dt` (`⌊T·dt / bin_s⌋ + 1` bins).
    pub fn new(frames: usize, dt: f64, bin_s: f64) -> Self {
        let frames_per_bin = ((bin_s / dt).round() as usize).max(1);
        let n = frames.saturating_sub(1) / frames_per_bin + 1;
        ClipBins {
            frames_per_bin,
            frames,
            failed: vec![0.0; n],
            current: vec![0.0; n],
        }
    }
    /// Bin of a frame.
    pub fn bin(&self, frame: usize) -> usize {
        (frame / self.frames_per_bin).min(self.failed.len() - 1)
    }
    /// The sampling probabilities `p ∝ f + uniform_ratio / bins`.
    pub fn probabilities(&self, uniform_ratio: f64) -> Vec<f64> {
        let n = self.failed.len() as f64;
        let raw: Vec<f64> = self.failed.iter().map(|f| f + uniform_ratio / n).collect();
        let total: f64 = raw.iter().sum();
        if total > 0.0 {
            raw.iter().map(|r| r / total).collect()
        } else {
            vec![1.0 / n; self.failed.len()]
        }
    }
    /// EMA smoothing step; clears the counters.
    pub fn smooth(&mut self, alpha: f64) {
        for (f, c) in self.failed.iter_mut().zip(self.current.iter_mut()) {
            *f = alpha * *c + (1.0 - alpha) * *f;
            *c = 0.0;
        }
    }
}

/// Draws an index from normalised probabilities.
pub fn draw(p: &[f64], rng: &mut impl Rng) -> usize {
    let u: f64 = rng.random();
    let mut acc = 0.0;
    for (i, pi) in p.iter().enumerate() {
        acc += pi;
        if u < acc {
            return i;
        }
    }
    p.len().saturating_sub(1)
}

/// A start frame for a clip with `bins`.
pub fn sample_frame(
    mode: PhaseSampling,
    bins: &ClipBins,
    probs: &[f64],
    rng: &mut impl Rng,
) -> usize {
    let last = bins.frames.saturating_sub(2); // leave at least one step before the motion end
    match mode {
        PhaseSampling::Start => 0,
        PhaseSampling::Uniform => rng.random_range(0..=last),
        PhaseSampling::Adaptive => {
            let b = draw(probs, rng);
            let lo = b * bins.frames_per_bin;
            let hi = ((b + 1) * bins.frames_per_bin).min(last + 1);
            if lo >= hi {
                last.min(lo)
            } else {
                rng.random_range(lo..hi)
            }
        }
    }
}
