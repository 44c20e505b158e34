//! Where an experiment's reference motions come from, and the env built on them.
//!
//! Human clips (`data.source: library | clips | interx`) are retargeted with the `retarget`
//! section, in parallel over clips. With `retarget.cache_dir` set, every retargeted pair is
//! kept as `<cache_dir>/<clip>/<method>-<hash>.npz` (+ `.report.json`), the hash covering
//! every input (`interplay_retarget::pipeline::input_hash`: crate version, method, params,
//! robot, body model, the clip's full content), so repeated runs and grid cells reuse it.
//! Each miss is computed in a private temporary folder and renamed into place, so parallel
//! cells never see a partial file (the same inputs give the same bytes either way).

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use interplay_envs::obs::ObsTermSpec;
use interplay_envs::sampling::{ClipOrder, PhaseSampling};
use interplay_envs::{EnvConfig, InteractionEnv, ReferencePair, RobotMotion};
use interplay_human::BodyModel;
use interplay_human::clip::TwoPersonClip;
use interplay_human::npz::NpzIn;
use interplay_retarget::pipeline::{input_hash, run_one};
use interplay_retarget::{Method, PreparedClip, RetargetContext, RetargetParams};
use interplay_robot::Robot;
use nalgebra::{UnitQuaternion, Vector3};
use rayon::prelude::*;

use crate::schema::DataSource;
use crate::{ExperimentError, LoadedExperiment};

/// The reference pairs an experiment trains on.
pub fn references(exp: &LoadedExperiment) -> Result<Vec<ReferencePair>, ExperimentError> {
    let data = &exp.experiment.data;
    // Human clips and the scripted library are pairs: two agents.
    let robots = exp
        .resolved
        .robots_for(2)
        .map_err(|e| invalid(exp, "robots", e))?;
    if data.source == DataSource::Scripted {
        return interplay_envs::scripted::library_of(&robots)
            .map_err(|e| invalid(exp, "data.source", e));
    }
    let clips = load_clips(exp)?;
    let body = body_model(exp)?;
    let ctx = match exp.resolved.shared_robot() {
        Some(robot) => RetargetContext::new(robot.clone(), body),
        None => RetargetContext::with_robots([robots[0].clone(), robots[1].clone()], body),
    };
    let section = &exp.experiment.retarget;
    let cache = &exp.resolved.cache_dir;
    clips
        .into_par_iter()
        .map(|clip| {
            let name = clip.name.clone();
            retarget_clip(
                &ctx,
                clip,
                section.method,
                &section.params,
                cache.as_deref(),
            )
            .map_err(|e| invalid(exp, "data.clips", format!("clip `{name}`: {e}")))
        })
        .collect()
}

/// Loads and crops the clips `data` selects.
pub fn load_clips(exp: &LoadedExperiment) -> Result<Vec<TwoPersonClip>, ExperimentError> {
    let data = &exp.experiment.data;
    let specs = clip_specs(exp)?;
    if specs.is_empty() {
        return Err(invalid(exp, "data.clips", "selects no clips"));
    }
    specs
        .iter()
        .map(|spec| {
            let clip = interplay_human::loaders::load_any(spec)
                .map_err(|e| invalid(exp, "data.clips", format!("`{spec}`: {e}")))?;
            match data.max_frames {
                Some(n) if n < clip.num_frames() => clip
                    .crop(0, n)
                    .map_err(|e| invalid(exp, "data.max_frames", e)),
                _ => Ok(clip),
            }
        })
        .collect()
}

/// The experiment of the held-out evaluation: `data.test_clips` loaded in place of
/// `data.clips`, every one of them played (`env.clips: all`); `None` without test clips.
pub fn held_out(exp: &LoadedExperiment) -> Result<Option<LoadedExperiment>, ExperimentError> {
    let test = &exp.experiment.data.test_clips;
    if test.is_empty() {
        return Ok(None);
    }
    let names = serde_json::to_string(test).unwrap_or_default();
    let mut config = exp.config.clone();
    // Merge patches merge maps: drop the env's clip selection first, then select all.
    for text in [
        format!("data.clips={names}"),
        "data.test_clips=[]".into(),
        "env.clips=null".into(),
        "env.clips=all".into(),
    ] {
        let o = interplay_core::config::Override::parse(&text)
            .map_err(|e| invalid(exp, "data.test_clips", e))?;
        config.apply(&o);
    }
    crate::from_config(config).map(Some)
}

/// Checks `data.test_clips`: every item selects clips and none of them is a training clip.
pub fn check_test_clips(exp: &LoadedExperiment) -> Result<(), ExperimentError> {
    let data = &exp.experiment.data;
    if data.test_clips.is_empty() {
        return Ok(());
    }
    if data.source == DataSource::Scripted {
        return Err(invalid(
            exp,
            "data.test_clips",
            "scripted data has no held-out clips (remove data.test_clips)",
        ));
    }
    let train = clip_specs(exp)?;
    let test = specs_of(exp, &data.test_clips, "data.test_clips")?;
    if let Some(both) = test.iter().find(|s| train.contains(s)) {
        return Err(invalid(
            exp,
            "data.test_clips",
            format!("`{both}` is also a training clip (data.clips); held-out clips must not be"),
        ));
    }
    Ok(())
}

/// The load specs (`load_any` arguments) of the selected clips, in selection order.
fn clip_specs(exp: &LoadedExperiment) -> Result<Vec<String>, ExperimentError> {
    specs_of(exp, &exp.experiment.data.clips, "data.clips")
}

/// The load specs of the clips `items` select (`key`: where the items were set).
fn specs_of(
    exp: &LoadedExperiment,
    items: &[String],
    key: &str,
) -> Result<Vec<String>, ExperimentError> {
    let data = &exp.experiment.data;
    let folder = match data.source {
        DataSource::Library | DataSource::Scripted => None,
        DataSource::Clips | DataSource::Interx => {
            let Some(path) = &exp.resolved.data_path else {
                return Err(invalid(
                    exp,
                    "data.source",
                    "`clips` and `interx` need data.path (a folder)",
                ));
            };
            Some(folder_items(exp, path)?)
        }
    };
    let mut specs = Vec::new();
    for (i, item) in items.iter().enumerate() {
        let picked = match &folder {
            None => library_items(item),
            Some(items) => items
                .iter()
                .filter(|(name, category, _)| item == "all" || item == name || item == category)
                .map(|(_, _, spec)| spec.clone())
                .collect(),
        };
        if picked.is_empty() {
            return Err(invalid(
                exp,
                &format!("{key}.{i}"),
                format!("`{item}` matches no clip (give `all`, a clip name or a category)"),
            ));
        }
        for spec in picked {
            if !specs.contains(&spec) {
                specs.push(spec);
            }
        }
    }
    Ok(specs)
}

/// Built-in library names an item selects (`all`, a category, or one clip name).
fn library_items(item: &str) -> Vec<String> {
    use interplay_human::library::{CATEGORIES, DEFAULT_VARIANTS, clip_names, parse_name};
    if item == "all" {
        clip_names(DEFAULT_VARIANTS)
    } else if CATEGORIES.contains(&item) {
        (0..DEFAULT_VARIANTS)
            .map(|v| format!("{item}_{v:02}"))
            .collect()
    } else if parse_name(item).is_some() {
        vec![item.to_owned()]
    } else {
        Vec::new()
    }
}

/// `(name, category, load spec)` of every clip in a folder: `*.npz` files (clips) or
/// sub-folders (Inter-X sequences, named `GgggTtttAaaaRrrr`), sorted by name.
fn folder_items(
    exp: &LoadedExperiment,
    dir: &Path,
) -> Result<Vec<(String, String, String)>, ExperimentError> {
    let interx = exp.experiment.data.source == DataSource::Interx;
    let entries = std::fs::read_dir(dir)
        .map_err(|e| invalid(exp, "data.path", format!("{}: {e}", dir.display())))?;
    let mut items = Vec::new();
    for entry in entries.flatten() {
        let path = entry.path();
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let category = if interx && path.is_dir() {
            interplay_human::loaders::interx::category_of(&stem).map(str::to_owned)
        } else if !interx && path.extension().is_some_and(|e| e == "npz") {
            Some(
                stem.rsplit_once('_')
                    .map_or(stem.as_str(), |(c, _)| c)
                    .to_owned(),
            )
        } else {
            None
        };
        if let Some(category) = category {
            items.push((stem, category, path.display().to_string()));
        }
    }
    items.sort();
    Ok(items)
}

/// The body model `data.body` names.
fn body_model(exp: &LoadedExperiment) -> Result<Arc<dyn BodyModel + Send + Sync>, ExperimentError> {
    let Some(path) = &exp.resolved.body_file else {
        return Ok(Arc::new(interplay_human::BuiltinBody::shared().clone()));
    };
    let model =
        interplay_human::SmplModel::load(path, None).map_err(|e| invalid(exp, "data.body", e))?;
    Ok(Arc::new(model))
}

/// Why a reference pair could not be made or read.
#[derive(Debug, thiserror::Error)]
pub enum ReferenceError {
    /// Retargeting the clip failed.
    #[error(transparent)]
    Retarget(#[from] interplay_retarget::RetargetError),
    /// The reference file could not be read (the message names it).
    #[error(transparent)]
    Read(#[from] interplay_human::HumanError),
    /// The file's joint names are not the robot's.
    #[error("{}: joint_names {message}", path.display())]
    JointNames {
        /// The reference file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The file's agents do not fit the robots given for them.
    #[error("{}: {message}", path.display())]
    Agents {
        /// The reference file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The retarget cache could not be written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
}

/// Retargets one clip (or reads it from the cache) and converts it into a reference pair.
pub fn retarget_clip(
    ctx: &RetargetContext,
    clip: TwoPersonClip,
    method: Method,
    params: &RetargetParams,
    cache: Option<&Path>,
) -> Result<ReferencePair, ReferenceError> {
    let hash = input_hash(ctx, method, params, &clip);
    let (name, category) = (clip.name.clone(), clip.category.clone());
    let key = format!("{}-{}", method.name(), &hash[..16]);
    // The name comes from the clip file: one safe component, so the cache stays in its folder.
    let final_dir = cache.map(|c| c.join(interplay_core::io::safe_file_name(&name)));
    if let Some(dir) = &final_dir {
        let npz = dir.join(format!("{key}.npz"));
        if npz.exists() {
            return read_reference(&npz, &name, &category, &ctx.robots());
        }
    }
    let scratch = scratch_dir(cache);
    let result = compute(ctx, clip, method, params, &hash, &scratch).and_then(|npz| {
        let pair = read_reference(&npz, &name, &category, &ctx.robots())?;
        if let Some(dir) = &final_dir {
            publish(&scratch, method, dir, &key)?;
        }
        Ok(pair)
    });
    let _ = std::fs::remove_dir_all(&scratch);
    result
}

fn compute(
    ctx: &RetargetContext,
    clip: TwoPersonClip,
    method: Method,
    params: &RetargetParams,
    hash: &str,
    scratch: &Path,
) -> Result<PathBuf, ReferenceError> {
    let prepared = PreparedClip::new(ctx, clip, params.contact_eps)?;
    let out = run_one(ctx, &prepared, method, params, scratch, hash)?;
    Ok(out.npz)
}

/// A folder no other thread or process uses: under the cache (same file system, so the
/// final renames are atomic) or the system temporary folder.
fn scratch_dir(cache: Option<&Path>) -> PathBuf {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let name = format!(".tmp-{}-{n}", std::process::id());
    match cache {
        Some(c) => c.join(name),
        None => std::env::temp_dir().join(format!("interplay-retarget{name}")),
    }
}

/// Moves the report, then the npz (whose presence marks a complete entry), into the cache.
fn publish(scratch: &Path, method: Method, dir: &Path, key: &str) -> Result<(), ReferenceError> {
    let io = |p: &Path, source: std::io::Error| ReferenceError::Io {
        path: p.to_owned(),
        source,
    };
    std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
    for ext in ["report.json", "npz"] {
        let from = scratch.join(format!("{}.{ext}", method.name()));
        let to = dir.join(format!("{key}.{ext}"));
        std::fs::rename(&from, &to).map_err(|e| io(&to, e))?;
    }
    Ok(())
}

/// Reads a reference npz (`interplay_retarget::reference` schema) as the env's pair, for
/// `robots` (one per agent of the file, or one for every agent): one model's arrays stacked
/// on an agent axis, or a mixed pair's arrays under `<agent>/<key>`.
pub fn read_reference(
    path: &Path,
    name: &str,
    category: &str,
    robots: &[&Robot],
) -> Result<ReferencePair, ReferenceError> {
    let mut z = NpzIn::open(path)?;
    let agents_error = |message: String| ReferenceError::Agents {
        path: path.to_owned(),
        message,
    };
    let Some(&robot) = robots.first() else {
        return Err(agents_error("no robot to read the file for".into()));
    };
    let names = interplay_core::env::agent_names(robots.len());
    let agents = if z.has(&format!("{}/joint_pos", names[0])) {
        let mut agents = Vec::new();
        for (name, robot) in names.iter().zip(robots) {
            agents.extend(read_agents(
                &mut z,
                path,
                &format!("{name}/"),
                robot,
                false,
            )?);
        }
        agents
    } else {
        let agents = read_agents(&mut z, path, "", robot, true)?;
        if robots.len() > 1 && robots.len() != agents.len() {
            return Err(agents_error(format!(
                "the file has {} agents, but {} robots were given",
                agents.len(),
                robots.len()
            )));
        }
        // One model for every agent: each robot of the pair must have its joints.
        if let Some(other) = robots
            .iter()
            .find(|r| r.model.dof_names() != robot.model.dof_names())
        {
            return Err(ReferenceError::JointNames {
                path: path.to_owned(),
                message: format!(
                    "are one model's for every agent, but robot `{}` has other joints",
                    other.config.name
                ),
            });
        }
        agents
    };
    let fps = z.f64_shaped("fps", &[Some(1)])?;
    Ok(ReferencePair {
        name: name.into(),
        category: category.into(),
        fps: fps.iter().next().copied().unwrap_or(30.0),
        agents,
    })
}

/// The motions under `prefix` (`""` or `humanoid_1/`) for `robot`, checked against the
/// robot's joint names: `stacked` arrays have the agents on their first axis (a retargeted
/// pair has two, a file may hold any number), the others hold one agent without that axis.
fn read_agents(
    z: &mut NpzIn,
    path: &Path,
    prefix: &str,
    robot: &Robot,
    stacked: bool,
) -> Result<Vec<RobotMotion>, ReferenceError> {
    let key = |k: &str| format!("{prefix}{k}");
    let names: Vec<String> = serde_json::from_str(&z.utf8(&key("joint_names"))?).map_err(|e| {
        ReferenceError::JointNames {
            path: path.to_owned(),
            message: e.to_string(),
        }
    })?;
    let expected = robot.model.dof_names();
    if names != expected {
        return Err(ReferenceError::JointNames {
            path: path.to_owned(),
            message: format!("{names:?} differ from the robot's {expected:?}"),
        });
    }
    let (dof, links) = (expected.len(), robot.model.links.len());
    let q_shape: &[Option<usize>] = if stacked {
        &[None, None, Some(dof)]
    } else {
        &[None, Some(dof)]
    };
    let q = z.f64_shaped(&key("joint_pos"), q_shape)?;
    let (n, t) = if stacked {
        (q.shape()[0], q.shape()[1])
    } else {
        (1, q.shape()[0])
    };
    let at = |shape: &[usize]| -> Vec<Option<usize>> {
        let lead = stacked.then_some(Some(n));
        lead.into_iter()
            .chain(shape.iter().map(|&d| Some(d)))
            .collect()
    };
    let pos = z.f64_shaped(&key("root_pos_w"), &at(&[t, 3]))?;
    let rot = z.f64_shaped(&key("root_quat_w"), &at(&[t, 4]))?;
    let mask = z.f64_shaped(&key("contact_mask"), &at(&[t, links]))?;
    let q: Vec<f64> = q.iter().copied().collect();
    let pos: Vec<f64> = pos.iter().copied().collect();
    let rot: Vec<f64> = rot.iter().copied().collect();
    let mask: Vec<f64> = mask.iter().copied().collect();
    let agent = |a: usize| RobotMotion {
        root_pos: (0..t)
            .map(|f| Vector3::from_column_slice(&pos[(a * t + f) * 3..][..3]))
            .collect(),
        root_rot: (0..t).map(|f| wxyz(&rot[(a * t + f) * 4..][..4])).collect(),
        q: q[a * t * dof..(a + 1) * t * dof].to_vec(),
        contact: (0..t)
            .map(|f| {
                mask[(a * t + f) * links..][..links]
                    .iter()
                    .map(|&m| m > 0.5)
                    .collect()
            })
            .collect(),
    };
    Ok((0..n).map(agent).collect())
}

fn wxyz(v: &[f64]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(v[0], v[1], v[2], v[3]))
}

/// Builds the vectorized env of an experiment with `n_envs` scenes (`eval`: the evaluation
/// protocol of pairs, see [`eval_config`]).
pub fn build_env(
    exp: &LoadedExperiment,
    n_envs: usize,
    eval: bool,
) -> Result<InteractionEnv, ExperimentError> {
    let library = references(exp)?;
    env_on(exp, &library, n_envs, eval)
}

/// The env of an experiment on already loaded references (see [`build_env`]).
pub fn env_on(
    exp: &LoadedExperiment,
    library: &[ReferencePair],
    n_envs: usize,
    eval: bool,
) -> Result<InteractionEnv, ExperimentError> {
    let mut cfg = exp.experiment.env.clone();
    if eval {
        cfg = eval_config(cfg);
    }
    InteractionEnv::with_robots(&cfg, &exp.resolved.robots, library, n_envs).map_err(|e| match e {
        interplay_envs::EnvsError::Config { key, message } if key == "robots" => {
            invalid(exp, "robots", message)
        }
        e => invalid(exp, "env", e),
    })
}

/// The evaluation variant of an env config: every episode starts at frame 0, clips go round
/// robin, the robots always collide with each other (no solo phase), and the policy observes
/// without noise (the noise is a training-time robustness device; the evaluated policy acts
/// on its means).
pub fn eval_config(mut cfg: EnvConfig) -> EnvConfig {
    cfg.reset.sampling = PhaseSampling::Start;
    cfg.reset.clip_order = ClipOrder::RoundRobin;
    cfg.sim.robot_collision = true;
    cfg.curriculum.solo_iterations = None;
    for spec in &mut cfg.observations.policy {
        if let ObsTermSpec::WithNoise { term, .. } = spec {
            *spec = ObsTermSpec::Name(std::mem::take(term));
        }
    }
    cfg
}

fn invalid(exp: &LoadedExperiment, key: &str, e: impl std::fmt::Display) -> ExperimentError {
    exp.invalid(key, e.to_string())
}
