//! Throughput benchmark of the standard H1 and G1 scenes (used by `interplay bench sim`, the crate's
//! bench target and `benchmarks/mujoco_compare.py`).
//!
//! Protocol (the same as the MuJoCo comparison): 1-s episodes (50 control steps of 4 physics
//! steps) from the stand pose with constant PD targets, reset after each episode; wall-clock
//! time over at least `seconds` per measurement. Single-thread numbers step one scene; the
//! all-threads numbers step a batch of scenes with rayon. Each backend in
//! [`BenchOptions::backends`] is measured in turn, in the same run.

use std::time::Instant;

use rayon::prelude::*;
use serde::Serialize;

use crate::backend::Backend;
use crate::config::{BackendKind, SimConfig};
use crate::error::SimError;
use crate::scene::Scene;
use crate::scenes::StandardScene;

/// What to measure.
#[derive(Clone, Debug)]
pub struct BenchOptions {
    /// Scenes to run.
    pub scenes: Vec<StandardScene>,
    /// Backends to time (each overrides `config.backend`).
    pub backends: Vec<BackendKind>,
    /// Minimum wall time per measurement (s).
    pub seconds: f64,
    /// Minimum number of 1-s episodes per measurement (fixed work when `seconds` is 0).
    pub min_episodes: usize,
    /// Scenes in the parallel batch.
    pub batch: usize,
    /// Threads for the parallel measurement (`None`: rayon's default, all cores).
    pub threads: Option<usize>,
    /// Simulation settings.
    pub config: SimConfig,
}

impl Default for BenchOptions {
    fn default() -> Self {
        BenchOptions {
            scenes: StandardScene::ALL.to_vec(),
            backends: vec![BackendKind::Rapier, BackendKind::Articulated],
            seconds: 2.0,
            min_episodes: 1,
            batch: 16,
            threads: None,
            config: SimConfig::default(),
        }
    }
}

/// One measurement.
#[derive(Clone, Debug, Serialize)]
pub struct BenchResult {
    /// Scene name.
    pub scene: String,
    /// Backend name (`rapier` | `articulated`).
    pub backend: String,
    /// Threads used.
    pub threads: usize,
    /// Scenes stepped (1 or the batch size).
    pub scenes: usize,
    /// Control steps per second, summed over scenes.
    pub control_steps_per_s: f64,
    /// Physics steps per second, summed over scenes.
    pub physics_steps_per_s: f64,
    /// Physics steps per second of the stepping thread's CPU time (single-thread rows on
    /// Linux; robust to a loaded machine, where wall time also counts other processes).
    pub physics_steps_per_cpu_s: Option<f64>,
    /// Mean number of touching collider pairs per physics step (scene 0).
    pub mean_contact_pairs: f64,
}

/// Control steps per 1-s episode.
fn episode_len(cfg: &SimConfig) -> usize {
    (1.0 / cfg.control_dt()).round().max(1.0) as usize
}

/// CPU time of the calling thread (s), from `/proc/thread-self/schedstat` (Linux only).
fn thread_cpu_seconds() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = s.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

/// Steps one scene in episodes until `seconds` have passed; returns control steps, elapsed
/// time and the mean contact-pair count.
fn run_scene(scene: &mut Scene, seconds: f64, min_episodes: usize) -> (usize, f64, f64) {
    let episode = episode_len(scene.config());
    let start = Instant::now();
    let (mut steps, mut pairs, mut episodes) = (0usize, 0usize, 0usize);
    while start.elapsed().as_secs_f64() < seconds || episodes < min_episodes.max(1) {
        episodes += 1;
        scene.reset();
        for _ in 0..episode {
            if scene.step().is_err() {
                break;
            }
            pairs += touching_pairs(scene);
            steps += 1;
        }
    }
    (
        steps,
        start.elapsed().as_secs_f64(),
        pairs as f64 / steps.max(1) as f64,
    )
}

/// Collider pairs in contact after the last physics step.
fn touching_pairs(scene: &Scene) -> usize {
    match scene {
        Scene::Rapier(s) => s
            .world()
            .narrow_phase
            .contact_pairs()
            .filter(|p| p.has_any_active_contact())
            .count(),
        Scene::Articulated(s) => s.contact_pairs(),
    }
}

fn backend_name(kind: BackendKind) -> &'static str {
    match kind {
        BackendKind::Rapier => "rapier",
        BackendKind::Articulated => "articulated",
    }
}

/// Runs the benchmark: for each scene and backend, one scene single-threaded, then a batch
/// on all threads.
pub fn run_bench(opts: &BenchOptions) -> Result<Vec<BenchResult>, SimError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads.unwrap_or(0))
        .build()
        .map_err(|e| SimError::param("threads", e.to_string()))?;
    let decimation = opts.config.decimation as f64;
    let mut out = Vec::new();
    for &kind in &opts.scenes {
        for &backend in &opts.backends {
            let mut config = opts.config.clone();
            config.backend = backend;
            out.extend(bench_one(opts, &pool, kind, config, decimation)?);
        }
    }
    Ok(out)
}

fn bench_one(
    opts: &BenchOptions,
    pool: &rayon::ThreadPool,
    kind: StandardScene,
    config: SimConfig,
    decimation: f64,
) -> Result<Vec<BenchResult>, SimError> {
    let backend = backend_name(config.backend).to_string();
    let spec = kind.spec(config)?;
    let mut scene = Scene::new(&spec)?;
    run_scene(&mut scene, 0.0, 1); // warm-up
    let cpu0 = thread_cpu_seconds();
    let (steps, secs, pairs) = run_scene(&mut scene, opts.seconds, opts.min_episodes);
    let cpu = thread_cpu_seconds()
        .zip(cpu0)
        .map(|(b, a)| b - a)
        .filter(|c| *c > 0.0);
    let mut out = vec![BenchResult {
        scene: kind.name(),
        backend: backend.clone(),
        threads: 1,
        scenes: 1,
        control_steps_per_s: steps as f64 / secs,
        physics_steps_per_s: steps as f64 * decimation / secs,
        physics_steps_per_cpu_s: cpu.map(|c| steps as f64 * decimation / c),
        mean_contact_pairs: pairs,
    }];
    if opts.batch == 0 {
        return Ok(out);
    }
    let mut batch = (0..opts.batch)
        .map(|_| Scene::new(&spec))
        .collect::<Result<Vec<_>, _>>()?;
    let start = Instant::now();
    let results: Vec<(usize, f64, f64)> = pool.install(|| {
        batch
            .par_iter_mut()
            .map(|s| run_scene(s, opts.seconds, opts.min_episodes))
            .collect()
    });
    let secs = start.elapsed().as_secs_f64();
    let steps: usize = results.iter().map(|r| r.0).sum();
    out.push(BenchResult {
        scene: kind.name(),
        backend,
        threads: pool.current_num_threads(),
        scenes: batch.len(),
        control_steps_per_s: steps as f64 / secs,
        physics_steps_per_s: steps as f64 * decimation / secs,
        physics_steps_per_cpu_s: None,
        mean_contact_pairs: results.first().map_or(0.0, |r| r.2),
    });
    Ok(out)
}

/// A plain-text table of the results.
pub fn format_table(results: &[BenchResult]) -> String {
    let mut s = format!(
        "{:<14} {:<12} {:>7} {:>6} {:>14} {:>14} {:>14} {:>9}\n",
        "scene",
        "backend",
        "threads",
        "scenes",
        "control/s",
        "physics/s",
        "physics/cpu-s",
        "contacts"
    );
    for r in results {
        s += &format!(
            "{:<14} {:<12} {:>7} {:>6} {:>14.0} {:>14.0} {:>14} {:>9.1}\n",
            r.scene,
            r.backend,
            r.threads,
            r.scenes,
            r.control_steps_per_s,
            r.physics_steps_per_s,
            r.physics_steps_per_cpu_s
                .map_or("-".to_string(), |v| format!("{v:.0}")),
            r.mean_contact_pairs
        );
    }
    s
}
