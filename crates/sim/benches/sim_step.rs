//! Throughput of the standard H1 scenes (`cargo bench -p interplay-sim`).
//!
//! Environment overrides: `SIM_SECONDS` (per measurement), `SIM_BATCH`, `SIM_EPISODES`, `SIM_SUBSTEPS`,
//! `SIM_PGS`, `SIM_LIMITS` (true/false), `SIM_RECYCLE`, `SIM_SCENE` (one_h1 | two_h1_apart | two_h1_touch), `SIM_BACKEND` (rapier |
//! articulated; default both), `SIM_JSON=true` (JSON lines). `SIM_BATCH=0` skips the batch.

use interplay_sim::BackendKind;
use interplay_sim::bench::{BenchOptions, format_table, run_bench};
use interplay_sim::scenes::StandardScene;

fn env<T: std::str::FromStr>(key: &str) -> Option<T> {
    std::env::var(key).ok().and_then(|v| v.parse().ok())
}

fn main() {
    let mut opts = BenchOptions {
        seconds: env("SIM_SECONDS").unwrap_or(2.0),
        batch: env("SIM_BATCH").unwrap_or(16),
        min_episodes: env("SIM_EPISODES").unwrap_or(1),
        ..Default::default()
    };
    if let Some(v) = env("SIM_SUBSTEPS") {
        opts.config.solver.substeps = v;
    }
    if let Some(v) = env("SIM_PGS") {
        opts.config.solver.pgs_iterations = v;
    }
    if let Some(v) = env("SIM_LIMITS") {
        opts.config.joint_limits = v;
    }
    if let Some(v) = env("SIM_RECYCLE") {
        opts.config.solver.contact_recycling = v;
    }
    if let Ok(name) = std::env::var("SIM_SCENE") {
        opts.scenes = StandardScene::ALL
            .into_iter()
            .filter(|s| s.name() == name)
            .collect();
    }
    match std::env::var("SIM_BACKEND").as_deref() {
        Ok("rapier") => opts.backends = vec![BackendKind::Rapier],
        Ok("articulated") => opts.backends = vec![BackendKind::Articulated],
        _ => {}
    }
    match run_bench(&opts) {
        Ok(results) if env::<bool>("SIM_JSON").unwrap_or(false) => {
            for r in &results {
                match serde_json::to_string(r) {
                    Ok(line) => println!("{line}"),
                    Err(e) => eprintln!("json: {e}"),
                }
            }
        }
        Ok(results) => print!("{}", format_table(&results)),
        Err(e) => eprintln!("benchmark failed: {e}"),
    }
}
