//! Throughput of each method on built-in clips: frames/s and the per-frame cost of each stage.

use crate::context::{Method, PreparedClip, RetargetContext, StageTimes};
use crate::error::Result;
use crate::methods::{RetargetParams, retargeter};
use interplay_human::library;
use std::time::Instant;

/// One method's measured throughput.
#[derive(Debug, Clone, serde::Serialize)]
pub struct BenchRow {
    /// Method name.
    pub method: String,
    /// Frames retargeted (both agents count as one pair-frame).
    pub frames: usize,
    /// Pair-frames per second over all stages (contacts included, shape fit excluded).
    pub frames_per_s: f64,
    /// Milliseconds per frame of each stage.
    pub ms_per_frame: StageTimes,
}

/// Benchmarks `methods` on one clip of each of `categories` (clips cut to `seconds`).
pub fn run(
    ctx: &RetargetContext,
    params: &RetargetParams,
    methods: &[Method],
    categories: &[&str],
    seconds: f64,
) -> Result<Vec<BenchRow>> {
    let mut clips = Vec::new();
    for cat in categories {
        if let Some(c) = library::CATEGORIES.iter().position(|x| x == cat) {
            clips.push(PreparedClip::new(
                ctx,
                library::generate(library::DEFAULT_SEED, c, 0, Some(seconds))?,
                params.contact_eps,
            )?);
        }
    }
    // Warm the shape-fit cache so it is not charged to the first clip.
    ctx.shapes_fitted(&params.shape_fit)?;
    ctx.shapes_fitted(&params.harmanoid.shape_fit)?;
    let mut rows = Vec::new();
    for &m in methods {
        let r = retargeter(m, params)?;
        let (mut frames, mut total, mut acc) = (0usize, 0.0, StageTimes::default());
        for clip in &clips {
            let start = Instant::now();
            let out = r.retarget_pair(ctx, clip)?;
            total += start.elapsed().as_secs_f64() + clip.contact_seconds;
            frames += clip.clip.num_frames();
            acc.contacts += out.times.contacts;
            acc.shape_fit += out.times.shape_fit;
            acc.root_offset += out.times.root_offset;
            acc.motion += out.times.motion;
        }
        let per = |s: f64| 1e3 * s / frames.max(1) as f64;
        rows.push(BenchRow {
            method: m.name().into(),
            frames,
            frames_per_s: frames as f64 / total.max(1e-12),
            ms_per_frame: StageTimes {
                contacts: per(acc.contacts),
                shape_fit: per(acc.shape_fit),
                root_offset: per(acc.root_offset),
                motion: per(acc.motion),
            },
        });
    }
    Ok(rows)
}

/// A markdown table of benchmark rows.
pub fn table(rows: &[BenchRow]) -> String {
    let mut s = String::from(
        "| method | frames | frames/s | contacts ms/f | shape fit ms/f | root offset ms/f | motion ms/f |\n|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let t = &r.ms_per_frame;
        s += &format!(
            "| {} | {} | {:.1} | {:.2} | {:.3} | {:.2} | {:.2} |\n",
            r.method, r.frames, r.frames_per_s, t.contacts, t.shape_fit, t.root_offset, t.motion
        );
    }
    s
}
