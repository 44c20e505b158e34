//! Evaluation of the deterministic policy, with one GIF per evaluated clip.
//!
//! [`evaluate`] rolls out until the requested number of episodes has finished and aggregates
//! the paper's metrics ([`EvalReport`], overall and per category). With a [`VideoRecorder`],
//! the first episode of every clip in env 0 is rendered to `<dir>/<clip>.gif`: both robots,
//! the reference as a ghost, and links touching the partner highlighted.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::learner::Learner;
use interplay_core::env::{StepOutput, VecMultiAgentEnv};
use interplay_envs::{EpisodeOutcome, EvalReport, EvalSummary, InteractionEnv};
use interplay_render::{
    Camera, GifPalette, GifWriter, RenderOptions, Renderer, RobotLook, Scene, palette,
};
use interplay_sim::Backend;
use serde_json::Value;

use crate::run::RunnerError;

/// How evaluation videos are rendered.
#[derive(Debug, Clone)]
pub struct VideoOptions {
    /// Frame width (px).
    pub width: u32,
    /// Frame height (px).
    pub height: u32,
    /// Render every this many control steps (2 at 50 Hz: a 25 fps video).
    pub every: usize,
    /// Draw the reference motion as a ghost.
    pub ghost: bool,
    /// Highlight links in contact with the partner robot.
    pub contacts: bool,
}

impl Default for VideoOptions {
    fn default() -> Self {
        Self {
            width: 320,
            height: 240,
            every: 2,
            ghost: true,
            contacts: true,
        }
    }
}

/// Force (N) of the partner on a link above which the link is drawn highlighted.
pub const CONTACT_HIGHLIGHT_N: f64 = 1.0;
/// Ghost opacity.
const GHOST_ALPHA: f32 = 0.35;

/// Writes one GIF per clip into a folder.
#[derive(Debug, Clone)]
pub struct VideoRecorder {
    /// Destination folder (created on the first video).
    pub dir: PathBuf,
    /// Rendering options.
    pub options: VideoOptions,
}

/// The outcome of [`evaluate`].
#[derive(Debug, Clone)]
pub struct Evaluation {
    /// Metrics overall and per category.
    pub report: EvalReport,
    /// How each episode ended, per robot (terminations and when).
    pub outcomes: Vec<EpisodeOutcome>,
    /// The GIFs written (one per clip whose first episode ran in env 0).
    pub videos: Vec<PathBuf>,
    /// Wall time of the whole evaluation (s).
    pub seconds: f64,
    /// Of which rendering and GIF encoding (s).
    pub video_seconds: f64,
}

/// One clip's video in progress.
struct Recording {
    path: PathBuf,
    gif: GifWriter,
    camera: Camera,
    steps: usize,
}

/// Rolls out the deterministic policy until `episodes` episodes have finished in total.
pub fn evaluate(
    policy: &dyn Learner,
    env: &mut InteractionEnv,
    seed: u64,
    episodes: usize,
    video: Option<&VideoRecorder>,
) -> Result<Evaluation, RunnerError> {
    if episodes == 0 {
        return Err("an evaluation needs at least one episode".into());
    }
    let start = Instant::now();
    let mut out = StepOutput::new(env.spec());
    env.set_recording(true);
    let _ = env.take_records();
    env.reset(seed.wrapping_add(1_000_003), &mut out)?;
    let mut records = Vec::new();
    let mut renderer = Renderer::new(RenderOptions { supersample: 1 });
    let mut done_clips = BTreeSet::new();
    let mut current: Option<Recording> = None;
    let (mut videos, mut video_seconds) = (Vec::new(), 0.0);
    let max_steps = 100_000;
    for _ in 0..max_steps {
        if records.len() >= episodes {
            break;
        }
        if let Some(v) = video {
            let t = Instant::now();
            if current.is_none() {
                current = start_video(env, v, &done_clips)?;
            }
            if let Some(rec) = current.as_mut() {
                if rec.steps.is_multiple_of(v.options.every.max(1)) {
                    let scene = frame_scene(env, 0, &v.options)?;
                    let (w, h) = (v.options.width, v.options.height);
                    rec.gif
                        .push(&renderer.render_new(&scene, &rec.camera, w, h)?)?;
                }
                rec.steps += 1;
            }
            video_seconds += t.elapsed().as_secs_f64();
        }
        let actions = policy.act_deterministic(&out.policy_obs)?;
        env.step(&actions, &mut out)?;
        records.extend(env.take_records());
        if out.episode_done.first() == Some(&true)
            && let Some(rec) = current.take()
        {
            let t = Instant::now();
            done_clips.insert(rec.path.clone());
            rec.gif.finish()?;
            videos.push(rec.path);
            video_seconds += t.elapsed().as_secs_f64();
        }
    }
    // An episode still running when enough others finished: keep what was rendered.
    if let Some(rec) = current.take()
        && !rec.gif.is_empty()
    {
        rec.gif.finish()?;
        videos.push(rec.path);
    }
    env.set_recording(false);
    records.truncate(episodes);
    let dt = env.control_dt();
    Ok(Evaluation {
        report: EvalReport::from_records(&records),
        outcomes: records.iter().map(|r| r.outcome(dt)).collect(),
        videos,
        seconds: start.elapsed().as_secs_f64(),
        video_seconds,
    })
}

/// Starts the video of env 0's current episode unless its clip already has one.
fn start_video(
    env: &mut InteractionEnv,
    v: &VideoRecorder,
    done: &BTreeSet<PathBuf>,
) -> Result<Option<Recording>, RunnerError> {
    let Some((clip, _)) = env.phase(0) else {
        return Ok(None);
    };
    let name = env.clip_names().get(clip).map(|n| (*n).to_owned());
    let Some(name) = name else { return Ok(None) };
    let path = v.dir.join(format!("{}.gif", crate::grid::slug(&name)));
    if done.contains(&path) {
        return Ok(None);
    }
    std::fs::create_dir_all(&v.dir)
        .map_err(|e| format!("cannot create video folder {}: {e}", v.dir.display()))?;
    let scene = frame_scene(env, 0, &v.options)?;
    let camera = fit_camera(&scene, &v.options)?;
    let (w, h, fps) = (v.options.width, v.options.height, video_fps(env, v));
    let gif = GifWriter::create_with(&path, w, h, fps, GifPalette::Scene)?;
    Ok(Some(Recording {
        path,
        gif,
        camera,
        steps: 0,
    }))
}

fn video_fps(env: &InteractionEnv, v: &VideoRecorder) -> f64 {
    let dt = env.track(0).map_or(0.02, |t| t.dt);
    (1.0 / (dt * v.options.every.max(1) as f64)).clamp(1.0, 50.0)
}

/// A camera framing the scene from the front-left, a little above, with room to move.
pub fn fit_camera(scene: &Scene, o: &VideoOptions) -> Result<Camera, RunnerError> {
    let aspect = f64::from(o.width) / f64::from(o.height.max(1));
    Ok(Camera::fit_spheres(
        &scene.bounding_spheres(),
        -70.0,
        12.0,
        40.0,
        aspect,
        1.3,
    )?)
}

/// Env `e`'s simulated robots, their reference ghosts and contact highlights.
pub fn frame_scene(
    env: &mut InteractionEnv,
    e: usize,
    o: &VideoOptions,
) -> Result<Scene, RunnerError> {
    let (clip, k) = env.phase(e).ok_or("env index out of range")?;
    let n = env.n_agents();
    let touching: Vec<Vec<bool>> = match env.scene_mut(e) {
        Some(s) if o.contacts => (0..n)
            .map(|a| {
                let f = s.contacts().robot_contact_magnitudes(a);
                f.iter().map(|x| *x > CONTACT_HIGHLIGHT_N).collect()
            })
            .collect(),
        _ => vec![Vec::new(); n],
    };
    let mut scene = Scene::new();
    for (a, touching) in touching.iter().enumerate() {
        let model = env.robot(a).model.clone();
        let sim = env.sim_frame(e, a).ok_or("no simulated frame")?;
        let mut look = RobotLook::solid(palette::robot(a));
        for (l, on) in touching.iter().enumerate() {
            if *on {
                look = look.with_highlight(l, palette::CONTACT);
            }
        }
        scene.add_robot(&model, &sim.link_pose, &look)?;
        if o.ghost
            && let Some(r) = env.track(clip).and_then(|t| t.frames[a].get(k))
        {
            scene.add_robot(
                &model,
                &r.link_pose,
                &RobotLook::ghost(palette::GHOST, GHOST_ALPHA),
            )?;
        }
    }
    Ok(scene)
}

/// The summary's numbers as `<prefix><field>` metrics (e.g. `eval/success_rate`).
pub fn summary_metrics(prefix: &str, s: &EvalSummary) -> Vec<(String, f64)> {
    let Ok(Value::Object(map)) = serde_json::to_value(s) else {
        return Vec::new();
    };
    map.into_iter()
        .filter_map(|(k, v)| Some((format!("{prefix}{k}"), v.as_f64()?)))
        .collect()
}

/// `eval.json`: the initial and final summaries, per category, how every final episode
/// ended (`episodes`, and `initial_episodes` when known), and the videos written.
pub fn eval_json(initial: Option<&InitialEval>, last: &Evaluation, base: &Path) -> Value {
    let videos: Vec<String> = last
        .videos
        .iter()
        .map(|p| p.strip_prefix(base).unwrap_or(p).display().to_string())
        .collect();
    let mut v = serde_json::json!({
        "final": last.report.all,
        "per_category": last.report.per_category,
        "episodes": last.outcomes,
        "videos": videos,
        "seconds": last.seconds,
        "video_seconds": last.video_seconds,
    });
    if let (Some(i), Some(obj)) = (initial, v.as_object_mut()) {
        obj.insert("initial".into(), serde_json::json!(i.report.all));
        obj.insert("initial_episodes".into(), serde_json::json!(i.outcomes));
    }
    v
}

/// The evaluation of the untrained policy (iteration 0), as `eval_initial.json` keeps it.
#[derive(Debug, Clone)]
pub struct InitialEval {
    /// Its metrics.
    pub report: EvalReport,
    /// How each of its episodes ended (empty when read from a run written before outcomes
    /// were recorded).
    pub outcomes: Vec<EpisodeOutcome>,
}
