//! Retargeting many clips: rayon over clips, per-clip errors that do not stop the others, a
//! progress bar, and a cache keyed by a hash of every input.
//!
//! Layout: `<out>/<clip>/<method>.npz` (schema in [`crate::reference`]) and
//! `<out>/<clip>/<method>.report.json` (`{input_hash, report, times}`). A clip/method whose
//! report file carries the same input hash as the current inputs and whose npz exists is not
//! recomputed. The hash covers the crate version, the method, all parameters, the robot
//! (model and resolved config), the body model and the clip's full content.

use crate::contact_map::{contact_masks, part_links};
use crate::context::{Method, PreparedClip, RetargetContext, StageTimes};
use crate::error::{Result, RetargetError};
use crate::methods::{RetargetParams, retargeter};
use crate::quality::{QualityReport, evaluate};
use crate::reference::write_pair_npz;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use interplay_human::clip::TwoPersonClip;
use interplay_robot::Robot;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// What to run.
#[derive(Debug, Clone)]
pub struct PipelineOptions {
    /// Methods to run on every clip.
    pub methods: Vec<Method>,
    /// Settings.
    pub params: RetargetParams,
    /// Output folder.
    pub out_dir: PathBuf,
    /// Show a progress bar (on stderr).
    pub progress: bool,
    /// Crop clips to at most this many frames.
    pub max_frames: Option<usize>,
}

/// The result of one clip and method.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ClipOutput {
    /// The reference npz.
    pub npz: PathBuf,
    /// Its quality report.
    pub report: QualityReport,
    /// Stage timings of the run that produced it.
    pub times: StageTimes,
    /// Whether it came from the cache.
    pub cached: bool,
}

/// One clip and method: its output or its error (shared: one failed preparation of a clip is
/// every method's error).
#[derive(Debug, Clone)]
pub struct ClipOutcome {
    /// Clip name (or the selection item that failed to load).
    pub clip: String,
    /// Method.
    pub method: Option<Method>,
    /// Output or error.
    pub result: std::result::Result<ClipOutput, Arc<RetargetError>>,
}

#[derive(Serialize, Deserialize)]
struct CacheRecord {
    input_hash: String,
    report: QualityReport,
    times: StageTimes,
}

/// Resolves a comma-separated clip selection: `all` (the built-in library), a built-in
/// category name (all its default variants), a built-in clip name, a clip npz file or an
/// Inter-X folder. Items that fail to load are returned as errors.
pub fn select_clips(selection: &str) -> Vec<(String, Result<TwoPersonClip>)> {
    use interplay_human::library;
    let mut out = Vec::new();
    for item in selection
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
    {
        let names: Vec<String> = if item == "all" || item == "builtin" {
            library::clip_names(library::DEFAULT_VARIANTS)
        } else if library::CATEGORIES.contains(&item) {
            (0..library::DEFAULT_VARIANTS)
                .map(|v| format!("{item}_{v:02}"))
                .collect()
        } else {
            vec![item.to_string()]
        };
        for n in names {
            let clip = interplay_human::loaders::load_any(&n).map_err(RetargetError::from);
            out.push((n, clip));
        }
    }
    out
}

/// The cache key of one clip and method: the crate version and a hash of its sources (any
/// code change invalidates the cache), the method, params, robot, body model and clip.
pub fn input_hash(
    ctx: &RetargetContext,
    method: Method,
    params: &RetargetParams,
    clip: &TwoPersonClip,
) -> String {
    let mut h = Sha256::new();
    h.update(env!("CARGO_PKG_VERSION"));
    h.update(env!("RETARGET_SOURCE_HASH"));
    h.update(method.name());
    h.update(serde_json::to_string(params).unwrap_or_default());
    // One robot hashes as it always did; a mixed pair hashes both, person 0's first.
    let robots: &[&Robot] = if ctx.same_robot() {
        &ctx.robots()[..1]
    } else {
        &ctx.robots()
    };
    for robot in robots {
        h.update(format!(
            "{:?}{:?}{:?}",
            robot.model.links,
            robot.model.joints,
            robot.resolved()
        ));
    }
    h.update(format!(
        "{}:{}:{}",
        ctx.body.name(),
        ctx.body.lbs().num_vertices(),
        ctx.body.num_betas()
    ));
    h.update(format!("{clip:?}"));
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

fn cached(dir: &Path, method: Method, hash: &str) -> Option<ClipOutput> {
    let npz = dir.join(format!("{}.npz", method.name()));
    let text = std::fs::read_to_string(dir.join(format!("{}.report.json", method.name()))).ok()?;
    let rec: CacheRecord = serde_json::from_str(&text).ok()?;
    (rec.input_hash == hash && npz.exists()).then_some(ClipOutput {
        npz,
        report: rec.report,
        times: rec.times,
        cached: true,
    })
}

fn write_atomic(path: &Path, text: &str) -> Result<()> {
    interplay_core::io::write_atomic(path, text).map_err(|e| RetargetError::File {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

/// Retargets one prepared clip with one method and writes its files.
pub fn run_one(
    ctx: &RetargetContext,
    clip: &PreparedClip,
    method: Method,
    params: &RetargetParams,
    dir: &Path,
    hash: &str,
) -> Result<ClipOutput> {
    let result = retargeter(method, params)?.retarget_pair(ctx, clip)?;
    let report = evaluate(ctx, clip, &result)?;
    let face = ctx.topology.face_joint.as_slice();
    let masks = contact_masks(
        &clip.contacts,
        [face, face],
        [&part_links(ctx.robot(0))?, &part_links(ctx.robot(1))?],
        ctx.robots().map(|r| r.model.links.len()),
    );
    let mut motions = result.motions.clone();
    for (motion, mask) in motions.iter_mut().zip(masks) {
        motion.contact = mask;
    }
    let provenance = serde_json::json!({
        "method": method.name(),
        "params": params,
        "clip": clip.clip.name,
        "clip_source": clip.clip.source,
        "category": clip.clip.category,
        "robot": if ctx.same_robot() {
            serde_json::json!(ctx.robot(0).config.name)
        } else {
            serde_json::json!(ctx.robots().map(|r| &r.config.name))
        },
        "body_model": ctx.body.name(),
        "input_hash": hash,
        "root_offset": result.root_offset.map(|(o, before, after)| serde_json::json!({"offset": o, "loss_before": before, "loss_after": after})),
        "interplay_retarget_version": env!("CARGO_PKG_VERSION"),
    });
    std::fs::create_dir_all(dir).map_err(|e| RetargetError::File {
        path: dir.to_path_buf(),
        message: e.to_string(),
    })?;
    let npz = dir.join(format!("{}.npz", method.name()));
    write_pair_npz(&npz, ctx.robots(), clip.clip.fps, &motions, &provenance)?;
    let rec = CacheRecord {
        input_hash: hash.to_string(),
        report: report.clone(),
        times: result.times,
    };
    let text = serde_json::to_string_pretty(&rec).map_err(|e| RetargetError::File {
        path: npz.clone(),
        message: e.to_string(),
    })?;
    write_atomic(&dir.join(format!("{}.report.json", method.name())), &text)?;
    Ok(ClipOutput {
        npz,
        report,
        times: result.times,
        cached: false,
    })
}

fn run_clip(
    ctx: &RetargetContext,
    name: &str,
    clip: TwoPersonClip,
    opts: &PipelineOptions,
) -> Vec<ClipOutcome> {
    let clip = match opts.max_frames {
        Some(n) => match clip.crop(0, n) {
            Ok(c) => c,
            Err(e) => {
                return vec![ClipOutcome {
                    clip: name.into(),
                    method: None,
                    result: Err(Arc::new(e.into())),
                }];
            }
        },
        None => clip,
    };
    // A clip's name comes from its file: made one safe component, so `../x` stays inside.
    let dir = opts
        .out_dir
        .join(interplay_core::io::safe_file_name(&clip.name));
    let mut prepared: Option<std::result::Result<PreparedClip, Arc<RetargetError>>> = None;
    opts.methods
        .iter()
        .map(|&m| {
            let hash = input_hash(ctx, m, &opts.params, &clip);
            let result = match cached(&dir, m, &hash) {
                Some(out) => Ok(out),
                None => {
                    let p = prepared.get_or_insert_with(|| {
                        PreparedClip::new(ctx, clip.clone(), opts.params.contact_eps)
                            .map_err(Arc::new)
                    });
                    match p {
                        Ok(p) => run_one(ctx, p, m, &opts.params, &dir, &hash).map_err(Arc::new),
                        Err(e) => Err(e.clone()),
                    }
                }
            };
            ClipOutcome {
                clip: clip.name.clone(),
                method: Some(m),
                result,
            }
        })
        .collect()
}

/// Runs every method on every clip in parallel (rayon); failures are per clip.
pub fn run(
    ctx: &RetargetContext,
    clips: Vec<(String, Result<TwoPersonClip>)>,
    opts: &PipelineOptions,
) -> Vec<ClipOutcome> {
    let bar = ProgressBar::new(clips.len() as u64);
    if opts.progress {
        bar.set_style(
            ProgressStyle::with_template("retarget {bar:30} {pos}/{len} clips {elapsed} {msg}")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
    } else {
        bar.set_draw_target(ProgressDrawTarget::hidden());
    }
    let outcomes: Vec<Vec<ClipOutcome>> = clips
        .into_par_iter()
        .map(|(name, clip)| {
            let out = match clip {
                Ok(c) => run_clip(ctx, &name, c, opts),
                Err(e) => vec![ClipOutcome {
                    clip: name.clone(),
                    method: None,
                    result: Err(Arc::new(e)),
                }],
            };
            if out.iter().any(|o| o.result.is_err()) {
                tracing::warn!(clip = %name, "retargeting failed for some methods");
            }
            bar.inc(1);
            out
        })
        .collect();
    bar.finish_and_clear();
    outcomes.into_iter().flatten().collect()
}
