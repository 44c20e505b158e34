//! `interplay train`: references → env → PPO/MAPPO → final evaluation, into a run directory.
//!
//! Run directory contents: `config.resolved.yaml`, `config.hash`, `metrics.jsonl`,
//! `metrics.csv`, `checkpoints/*.safetensors`, `eval.json`, `status.json`.

use std::path::Path;

use candle_core::Device;
use interplay_algos::ppo::Ppo;
use interplay_algos::trainer::{TrainOptions, train};
use interplay_core::env::{StepOutput, VecMultiAgentEnv};
use interplay_envs::{EvalReport, InteractionEnv};
use serde_json::{Value, json};

use crate::LoadedExperiment;
pub use crate::data::{build_env, references};
use crate::run::{Runner, RunnerError};

/// Trains one experiment into `run_dir` and evaluates the final policy; returns the summary.
pub fn train_experiment(
    exp: &LoadedExperiment,
    run_dir: &Path,
    progress: bool,
) -> Result<Value, RunnerError> {
    let run = &exp.experiment.run;
    let mut env = build_env(exp, run.n_envs, false)?;
    let mut eval_env = build_env(exp, 1, true)?;
    let seed = run.seeds.first().copied().unwrap_or(0);
    let mut algo_cfg = exp.experiment.algo.clone();
    algo_cfg.seed = seed;
    let mut ppo = Ppo::new(algo_cfg, env.spec(), &Device::Cpu)?;
    let opts = TrainOptions {
        iterations: run.iterations,
        run_dir: Some(run_dir.to_owned()),
        checkpoint_every: run.checkpoint_every,
        progress,
    };
    let before = evaluate(&ppo, &mut eval_env, seed, run.eval_episodes)?;
    let last = train(&mut ppo, &mut env, &opts)?;
    let after = evaluate(&ppo, &mut eval_env, seed, run.eval_episodes)?;
    let eval =
        json!({"initial": before.all, "final": after.all, "per_category": after.per_category});
    let text = serde_json::to_string_pretty(&eval)?;
    interplay_core::io::write_atomic(run_dir.join("eval.json"), text)?;
    Ok(json!({
        "iterations": ppo.iteration(),
        "env_steps": ppo.env_steps(),
        "final_episodic_return": last.get("charts/episodic_return"),
        "eval": after.all,
        "eval_initial": before.all,
    }))
}

/// Rolls out the deterministic policy until `episodes` episodes have finished in total.
pub fn evaluate(
    ppo: &Ppo,
    env: &mut InteractionEnv,
    seed: u64,
    episodes: usize,
) -> Result<EvalReport, RunnerError> {
    let mut out = StepOutput::new(env.spec());
    env.set_recording(true);
    let _ = env.take_records();
    env.reset(seed.wrapping_add(1_000_003), &mut out)?;
    let mut records = Vec::new();
    let max_steps = 100_000;
    for _ in 0..max_steps {
        if records.len() >= episodes {
            break;
        }
        let actions = ppo.act_deterministic(&out.policy_obs)?;
        env.step(&actions, &mut out)?;
        records.extend(env.take_records());
    }
    env.set_recording(false);
    records.truncate(episodes);
    Ok(EvalReport::from_records(&records))
}

/// The grid runner that trains each cell.
#[derive(Debug, Default)]
pub struct TrainRunner;

impl Runner for TrainRunner {
    fn run(
        &self,
        exp: &LoadedExperiment,
        run_dir: &Path,
        threads: usize,
    ) -> Result<Value, RunnerError> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads.max(1))
            .build()?;
        pool.install(|| train_experiment(exp, run_dir, false))
    }
}
