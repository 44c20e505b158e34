//! `interplay eval <run|checkpoint>` and `interplay render <run|clip>`.
//!
//! A run directory is loaded from its `config.resolved.yaml` and its newest valid
//! checkpoint; a checkpoint path uses the run directory two levels up
//! (`<run>/checkpoints/iter_N.safetensors`).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use interplay_core::env::VecMultiAgentEnv;
use interplay_experiment::LoadedExperiment;
use interplay_experiment::eval::{VideoOptions, VideoRecorder, eval_json, evaluate};
use interplay_experiment::learner::load_for_eval;
use interplay_experiment::train::{build_env, write_json};

/// What `eval` and `render` act on.
pub struct Target {
    /// The run directory.
    pub run_dir: PathBuf,
    /// The checkpoint to load.
    pub checkpoint: PathBuf,
}

/// Resolves a run directory or a checkpoint file.
pub fn resolve_target(arg: &Path) -> Result<Target> {
    if arg.is_file() {
        let run_dir = arg
            .parent()
            .and_then(Path::parent)
            .map(Path::to_owned)
            .with_context(|| {
                format!("{}: a checkpoint lies in <run>/checkpoints/", arg.display())
            })?;
        interplay_algos::checkpoint::verify(arg)?;
        return Ok(Target {
            run_dir,
            checkpoint: arg.to_owned(),
        });
    }
    if !arg.join("config.resolved.yaml").is_file() {
        bail!(
            "{}: not a run directory (no config.resolved.yaml) nor a checkpoint file",
            arg.display()
        );
    }
    let (found, rejected) = interplay_algos::checkpoint::latest_valid(&arg.join("checkpoints"));
    for r in rejected {
        tracing::warn!("skipping checkpoint: {r}");
    }
    let (checkpoint, _) =
        found.with_context(|| format!("{}: no valid checkpoint in checkpoints/", arg.display()))?;
    Ok(Target {
        run_dir: arg.to_owned(),
        checkpoint,
    })
}

/// The run's experiment with `--set` overrides and an optional clip selection.
pub fn load_run(run_dir: &Path, clips: Option<&str>, set: &[String]) -> Result<LoadedExperiment> {
    let mut overrides = set.to_vec();
    if let Some(c) = clips {
        let names: Vec<String> = c.split(',').map(|s| format!("\"{}\"", s.trim())).collect();
        // Merge patches merge maps: drop the run's selection first, then set the names.
        overrides.push("env.clips=null".into());
        overrides.push(format!("env.clips={{names: [{}]}}", names.join(", ")));
    }
    Ok(interplay_experiment::load_run(run_dir, &overrides)?)
}

/// Evaluates a run's policy on its (or the chosen) clips; writes `eval.json` and one GIF per
/// clip into `out` (default `<run>/eval/`); returns a per-category table.
pub fn eval(
    target: &Path,
    clips: Option<&str>,
    episodes: Option<usize>,
    out: Option<&Path>,
    video: bool,
    set: &[String],
) -> Result<String> {
    if episodes == Some(0) {
        anyhow::bail!("--episodes must be >= 1 (an evaluation of no episodes has no success rate)");
    }
    let t = resolve_target(target)?;
    let exp = load_run(&t.run_dir, clips, set)?;
    let out = out.map_or_else(|| t.run_dir.join("eval"), Path::to_owned);
    std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
    let mut env = build_env(&exp, 1, true)?;
    let policy = load_for_eval(&t.checkpoint, env.spec()).map_err(|e| anyhow::anyhow!("{e}"))?;
    let episodes = episodes.unwrap_or(exp.experiment.run.eval_episodes);
    let rec = video.then(|| VideoRecorder {
        dir: out.join("videos"),
        options: VideoOptions::default(),
    });
    let seed = exp.experiment.run.seeds.first().copied().unwrap_or(0);
    let ev = evaluate(policy.as_ref(), &mut env, seed, episodes, rec.as_ref())
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let mut json = eval_json(None, &ev, &out);
    if let Some(o) = json.as_object_mut() {
        o.insert(
            "checkpoint".into(),
            t.checkpoint.display().to_string().into(),
        );
    }
    let path = out.join("eval.json");
    write_json(&path, &json).map_err(|e| anyhow::anyhow!("{e}"))?;
    let mut text = format!(
        "checkpoint: {}\nwrote {} ({} episodes, {} videos, {:.1} s of which video {:.1} s)\n\n",
        t.checkpoint.display(),
        path.display(),
        ev.report.all.episodes,
        ev.videos.len(),
        ev.seconds,
        ev.video_seconds
    );
    text.push_str("| category | episodes | success | E_g-MPJPE mm | E_MPJPE mm | Contact F1 |\n");
    text.push_str("|---|---|---|---|---|---|\n");
    let all = "all".to_string();
    let rows = ev
        .report
        .per_category
        .iter()
        .chain(std::iter::once((&all, &ev.report.all)));
    for (cat, s) in rows {
        let f1 = s.contact_f1.map_or("-".to_string(), |f| format!("{f:.3}"));
        text.push_str(&format!(
            "| {cat} | {} | {:.3} | {:.1} | {:.1} | {f1} |\n",
            s.episodes, s.success_rate, s.g_mpjpe_mm, s.mpjpe_mm
        ));
    }
    Ok(text)
}

/// `render`: a run directory or `.safetensors` checkpoint renders the policy, a robot (`h1` or
/// an existing file) its pose, anything else is taken as a clip name.
pub fn render(
    target: &str,
    out: &Path,
    clip: Option<&str>,
    config: Option<&Path>,
    (width, height): (u32, u32),
) -> Result<String> {
    let path = Path::new(target);
    if path.is_dir() || target.ends_with(".safetensors") {
        return render_run(path, clip, out, width, height);
    }
    if interplay_robot::RobotTarget::names_a_robot(target) {
        return crate::render_cmd::render_robot_pose(target, out, width, height);
    }
    render_clip(target, config, out, width, height)
}

/// `render <run> --out x.gif`: one episode of the run's final policy on `clip` (default: the
/// first clip), robots with the reference ghost and contact highlights.
pub fn render_run(
    run_dir: &Path,
    clip: Option<&str>,
    out: &Path,
    width: u32,
    height: u32,
) -> Result<String> {
    check_gif(out)?;
    let t = resolve_target(run_dir)?;
    let exp = load_run(&t.run_dir, clip, &[])?;
    let mut env = build_env(&exp, 1, true)?;
    let policy = load_for_eval(&t.checkpoint, env.spec()).map_err(|e| anyhow::anyhow!("{e}"))?;
    let tmp = out.with_extension("frames");
    let rec = VideoRecorder {
        dir: tmp.clone(),
        options: VideoOptions {
            width,
            height,
            ..VideoOptions::default()
        },
    };
    let seed = exp.experiment.run.seeds.first().copied().unwrap_or(0);
    let ev = evaluate(policy.as_ref(), &mut env, seed, 1, Some(&rec))
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let first = ev
        .videos
        .first()
        .context("the episode produced no frames")?;
    std::fs::rename(first, out)
        .with_context(|| format!("cannot move the video to {}", out.display()))?;
    let _ = std::fs::remove_dir_all(&tmp);
    Ok(format!(
        "wrote {} ({width}x{height}): policy of {} on clip `{}`, success {}",
        out.display(),
        t.checkpoint.display(),
        env.clip_names().first().copied().unwrap_or("?"),
        ev.report.all.success_rate
    ))
}

fn check_gif(out: &Path) -> Result<()> {
    match out.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("gif") => Ok(()),
        _ => bail!("output '{}': a motion renders to .gif", out.display()),
    }
}

/// The experiment `render <clip>` reads clips through: `--config` if given, else the
/// embedded defaults on the built-in (or scripted) library.
pub fn clip_experiment(clip: &str, config: Option<&Path>) -> Result<LoadedExperiment> {
    let set = vec![
        "env.clips=null".to_string(),
        format!("env.clips={{clip: \"{clip}\"}}"),
    ];
    if let Some(c) = config {
        return Ok(interplay_experiment::load(c, &set)?);
    }
    let robot = interplay_robot::Robot::h1();
    let scripted = interplay_envs::scripted::library(&robot)?;
    let source = if scripted.iter().any(|p| p.name == clip) {
        "scripted".to_string()
    } else {
        format!("library\n  clips: [\"{clip}\"]")
    };
    let dir = std::env::temp_dir().join(format!("interplay-render-{}", std::process::id()));
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let file = dir.join("clip.yaml");
    std::fs::write(&file, format!("name: render\ndata:\n  source: {source}\n"))
        .with_context(|| format!("cannot write {}", file.display()))?;
    let loaded = interplay_experiment::load(&file, &set);
    let _ = std::fs::remove_dir_all(&dir);
    Ok(loaded?)
}

/// `render <clip> --out x.gif`: the clip's reference motion (as the env sees it after
/// retargeting) on both robots, with the reference contact links highlighted.
pub fn render_clip(
    clip: &str,
    config: Option<&Path>,
    out: &Path,
    width: u32,
    height: u32,
) -> Result<String> {
    use interplay_render::{GifPalette, GifWriter, Renderer, RobotLook, Scene, palette};
    check_gif(out)?;
    let exp = clip_experiment(clip, config)?;
    let env = build_env(&exp, 1, true)?;
    let track = env.track(0).context("no clip")?;
    let o = VideoOptions {
        width,
        height,
        ..VideoOptions::default()
    };
    let scene_at = |k: usize| -> Result<Scene> {
        let mut scene = Scene::new();
        for (a, contact) in track.contact.iter().enumerate() {
            let mut look = RobotLook::solid(palette::robot(a));
            for (l, on) in contact[k].iter().enumerate() {
                if *on {
                    look = look.with_highlight(l, palette::CONTACT);
                }
            }
            scene.add_robot(&env.robot(a).model, &track.frames[a][k].link_pose, &look)?;
        }
        Ok(scene)
    };
    let camera = interplay_experiment::eval::fit_camera(&scene_at(0)?, &o)
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let fps = (1.0 / (track.dt * o.every as f64)).clamp(1.0, 50.0);
    let mut gif = GifWriter::create_with(out, width, height, fps, GifPalette::Scene)?;
    let mut renderer = Renderer::default();
    for k in (0..track.len()).step_by(o.every) {
        gif.push(&renderer.render_new(&scene_at(k)?, &camera, width, height)?)?;
    }
    let frames = gif.len();
    gif.finish()?;
    Ok(format!(
        "wrote {} ({width}x{height}, {frames} frames at {fps:.0} fps): reference motion of `{}` ({})",
        out.display(),
        track.name,
        track.category
    ))
}
