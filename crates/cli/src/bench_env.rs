//! `interplay bench env`: training-env throughput of an experiment, per physics backend.
//!
//! Builds the env of an experiment YAML exactly as `train` does (data, retargeting through the
//! experiment's cache, `run.n_envs` scenes), then steps it with zero (or uniform random)
//! actions for a wall-clock budget on each backend in turn, in the same run. An env step is
//! one control step of one scene (physics, terminations, rewards, auto-resets, observations);
//! an agent step is one robot's share of it.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, bail};
use clap::Args;
use interplay_core::env::{StepOutput, VecMultiAgentEnv};
use interplay_experiment::data::{env_on, references};
use interplay_sim::BackendKind;
use rand::{Rng, SeedableRng};
use serde::Serialize;

/// Options of `interplay bench env`.
#[derive(Debug, Clone, Args)]
pub struct BenchEnvOpts {
    /// The experiment YAML whose env is stepped.
    #[arg(default_value = "experiments/quickstart.yaml")]
    pub file: PathBuf,
    /// Parallel scenes (default: the experiment's `run.n_envs`).
    #[arg(long)]
    pub n_envs: Option<usize>,
    /// Wall time per backend (s).
    #[arg(long, default_value_t = 3.0)]
    pub seconds: f64,
    /// Threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Only this backend: rapier or articulated (default: both, in the same run).
    #[arg(long)]
    pub backend: Option<String>,
    /// Uniform random actions in [-1, 1] instead of zeros.
    #[arg(long)]
    pub random: bool,
    /// Override a key of the experiment: `--set env.episode_s=2` (value parsed as YAML).
    #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
    pub set: Vec<String>,
    /// Print one JSON object per backend (JSON lines) instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// One backend's measurement.
#[derive(Debug, Clone, Serialize)]
pub struct BenchEnvRow {
    /// Physics backend.
    pub backend: BackendKind,
    /// Scenes stepped together.
    pub n_envs: usize,
    /// Robots per scene.
    pub n_agents: usize,
    /// rayon threads.
    pub threads: usize,
    /// `zero` or `random`.
    pub actions: &'static str,
    /// Control steps of the whole batch.
    pub control_steps: usize,
    /// Wall time (s).
    pub seconds: f64,
    /// Control steps × scenes per second.
    pub env_steps_per_s: f64,
    /// Env steps/s × robots per scene.
    pub agent_steps_per_s: f64,
    /// Share of the env step's CPU time spent in physics (%).
    pub physics_pct: f64,
}

/// Runs the benchmark; returns a table, or JSON lines with `json`.
pub fn bench_env(opts: &BenchEnvOpts) -> anyhow::Result<String> {
    let backends = crate::bench_sim::backends_arg(opts.backend.as_deref())?;
    if !(opts.seconds.is_finite() && opts.seconds >= 0.0) {
        bail!("--seconds must be finite and >= 0, got {}", opts.seconds);
    }
    // `--n-envs` as an override, so the experiment's own limits on run.n_envs check it.
    let mut set = opts.set.clone();
    set.extend(opts.n_envs.map(|n| format!("run.n_envs={n}")));
    let exp = interplay_experiment::load(&opts.file, &set)?;
    let n_envs = exp.experiment.run.n_envs;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(interplay_experiment::run::clamp_threads(
            opts.threads.unwrap_or(0),
        ))
        .build()?;
    let threads = pool.current_num_threads();
    // References once (retargeted or from the cache), shared by both backends' envs.
    let library = pool.install(|| references(&exp))?;
    let mut rows = Vec::new();
    for backend in backends {
        let mut exp = exp.clone();
        exp.experiment.env.sim.backend = backend;
        let row = pool
            .install(|| {
                let mut env = env_on(&exp, &library, n_envs, false)?;
                measure(&mut env, opts, threads)
            })
            .with_context(|| format!("stepping the env on {backend:?}"))?;
        rows.push(BenchEnvRow { backend, ..row });
    }
    if opts.json {
        let lines: Vec<String> = rows
            .iter()
            .map(serde_json::to_string)
            .collect::<Result<_, _>>()?;
        return Ok(lines.join("\n") + "\n");
    }
    let mut text = format!(
        "interplay env benchmark: {}, {} envs x {} agents, {} threads, {} actions, {} s per backend\n\
         backend        control steps   env steps/s   agent steps/s   physics share\n",
        opts.file.display(),
        n_envs,
        rows.first().map_or(0, |r| r.n_agents),
        threads,
        if opts.random { "random" } else { "zero" },
        opts.seconds,
    );
    for r in &rows {
        let name = serde_json::to_value(r.backend)?;
        text.push_str(&format!(
            "{:<14} {:>13} {:>13.0} {:>15.0} {:>14.1}%\n",
            name.as_str().unwrap_or("?"),
            r.control_steps,
            r.env_steps_per_s,
            r.agent_steps_per_s,
            r.physics_pct
        ));
    }
    Ok(text)
}

/// Steps `env` for `opts.seconds` (at least one control step) after a reset.
fn measure(
    env: &mut interplay_envs::InteractionEnv,
    opts: &BenchEnvOpts,
    threads: usize,
) -> anyhow::Result<BenchEnvRow> {
    let spec = env.spec().clone();
    let mut out = StepOutput::new(&spec);
    let mut actions = vec![0.0f32; spec.n_envs * spec.n_agents() * spec.act_dim()];
    let mut rng = rand::rngs::StdRng::seed_from_u64(0);
    env.reset(0, &mut out)?;
    env.take_timing();
    let t0 = Instant::now();
    let mut steps = 0;
    while steps == 0 || t0.elapsed().as_secs_f64() < opts.seconds {
        if opts.random {
            actions.fill_with(|| rng.random_range(-1.0..=1.0));
        }
        env.step(&actions, &mut out)?;
        steps += 1;
    }
    let seconds = t0.elapsed().as_secs_f64();
    let (work, physics) = env.take_timing();
    let env_steps_per_s = (steps * spec.n_envs) as f64 / seconds;
    Ok(BenchEnvRow {
        backend: BackendKind::default(),
        n_envs: spec.n_envs,
        n_agents: spec.n_agents(),
        threads,
        actions: if opts.random { "random" } else { "zero" },
        control_steps: steps,
        seconds,
        env_steps_per_s,
        agent_steps_per_s: env_steps_per_s * spec.n_agents() as f64,
        physics_pct: if work > 0.0 {
            100.0 * physics / work
        } else {
            f64::NAN
        },
    })
}
