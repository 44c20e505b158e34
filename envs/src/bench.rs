//! Env throughput benchmark (`interplay bench env`, the crate's bench target).
//!
//! Two measurements on the same scenes (the scripted `reach_hands` pair, zero actions):
//! 1. the full env step (physics, terminations, rewards, resets, observations);
//! 2. raw physics: the same scenes stepped with the same PD targets and nothing else
//!    ([`InteractionEnv::step_physics_only`]), reset to the reference start every episode.
//!
//! It also times the physics inside the env step itself, so the overhead figure does not
//! depend on the two runs following the same trajectories.

use std::time::Instant;

use serde::Serialize;

use interplay_core::env::{StepOutput, VecMultiAgentEnv};
use interplay_robot::Robot;

use crate::config::{ClipSelection, EnvConfig};
use crate::env::InteractionEnv;
use crate::error::{EnvsError, Result};
use crate::scripted::library;

/// Benchmark settings.
#[derive(Clone, Debug)]
pub struct BenchEnvOptions {
    /// Scenes (envs).
    pub n_envs: usize,
    /// Control steps per measurement.
    pub steps: usize,
    /// rayon threads (`None`: all cores).
    pub threads: Option<usize>,
}

impl Default for BenchEnvOptions {
    fn default() -> Self {
        BenchEnvOptions {
            n_envs: 8,
            steps: 200,
            threads: None,
        }
    }
}

/// Results.
#[derive(Clone, Debug, Serialize)]
pub struct BenchEnvReport {
    /// Envs.
    pub n_envs: usize,
    /// Threads.
    pub threads: usize,
    /// Env control steps per second (summed over envs), full step.
    pub env_steps_per_s: f64,
    /// Control steps per second of raw physics on the same scenes.
    pub physics_steps_per_s: f64,
    /// `physics / env − 1` in percent.
    pub overhead_pct: f64,
    /// Share of the env step's CPU time outside physics, from timers inside the step (%).
    pub in_step_overhead_pct: f64,
    /// Observation dimension (policy, critic, state).
    pub dims: [usize; 3],
}

/// Runs the benchmark.
pub fn bench_env(opts: &BenchEnvOptions) -> Result<BenchEnvReport> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads.unwrap_or(0))
        .build()
        .map_err(|e| EnvsError::config("threads", e.to_string()))?;
    pool.install(|| run(opts, pool.current_num_threads()))
}

fn run(opts: &BenchEnvOptions, threads: usize) -> Result<BenchEnvReport> {
    let robot = Robot::h1();
    let lib = library(&robot)?;
    let cfg = EnvConfig {
        clips: ClipSelection::Clip("reach_hands".into()),
        ..EnvConfig::default()
    };
    let mut env = InteractionEnv::new(&cfg, &robot, &lib, opts.n_envs)?;
    let spec = env.spec().clone();
    let mut out = StepOutput::new(&spec);
    let actions = vec![0.0f32; spec.n_envs * spec.n_agents() * spec.act_dim()];
    let backend = |e: interplay_core::env::EnvError| EnvsError::config("bench", e.to_string());
    env.reset(0, &mut out).map_err(backend)?;
    env.take_timing();
    let t0 = Instant::now();
    for _ in 0..opts.steps {
        env.step(&actions, &mut out).map_err(backend)?;
    }
    let env_s = t0.elapsed().as_secs_f64();
    let (work, physics) = env.take_timing();
    env.reset(0, &mut out).map_err(backend)?;
    let t1 = Instant::now();
    for _ in 0..opts.steps {
        env.step_physics_only(&actions).map_err(backend)?;
    }
    let phys_s = t1.elapsed().as_secs_f64();
    let n = (opts.steps * opts.n_envs) as f64;
    let dims = [spec.policy_dim(), spec.critic_dim(), spec.state_dim()];
    Ok(BenchEnvReport {
        n_envs: opts.n_envs,
        threads,
        env_steps_per_s: n / env_s,
        physics_steps_per_s: n / phys_s,
        overhead_pct: (env_s / phys_s - 1.0) * 100.0,
        in_step_overhead_pct: if physics > 0.0 {
            (work - physics) / physics * 100.0
        } else {
            f64::NAN
        },
        dims,
    })
}
