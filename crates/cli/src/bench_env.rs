//! `interplay bench env`: env control steps/s (observations and rewards included) against raw
//! physics of the same scenes.

use interplay_envs::bench::{BenchEnvOptions, bench_env as run_bench};

/// Runs the env benchmark with `n_envs` scenes, `steps` control steps and `threads` rayon
/// threads (`None`: all cores); returns a text table, or JSON when `json` is set.
pub fn bench_env(
    n_envs: usize,
    steps: usize,
    threads: Option<usize>,
    json: bool,
) -> anyhow::Result<String> {
    let report = run_bench(&BenchEnvOptions {
        n_envs,
        steps,
        threads,
    })?;
    if json {
        return Ok(serde_json::to_string_pretty(&report)?);
    }
    Ok(format!(
        "env            envs threads   env steps/s   physics steps/s   overhead   in-step overhead\n\
         interaction    {:>4} {:>7} {:>13.0} {:>17.0} {:>9.1}% {:>17.1}%\n\
         observation dims (policy, critic, state): {:?}\n",
        report.n_envs,
        report.threads,
        report.env_steps_per_s,
        report.physics_steps_per_s,
        report.overhead_pct,
        report.in_step_overhead_pct,
        report.dims
    ))
}
