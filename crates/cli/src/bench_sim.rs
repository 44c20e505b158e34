//! `interplay bench sim`: physics throughput of the standard H1 and G1 scenes (one robot, two
//! robots 1 m apart, two robots touching hands), single-threaded and on all threads with a batch of
//! scenes. Compare with MuJoCo via `benchmarks/mujoco_compare.py`.

use anyhow::{Context, bail};
use clap::Args;
use interplay_sim::BackendKind;
use interplay_sim::bench::{BenchOptions, format_table, run_bench};
use interplay_sim::scenes::StandardScene;

/// Options of `interplay bench sim`.
#[derive(Debug, Clone, Args)]
pub struct BenchSimOpts {
    /// Minimum wall time per measurement (s).
    #[arg(long, default_value_t = 2.0)]
    pub seconds: f64,
    /// Scenes in the all-threads batch.
    #[arg(long, default_value_t = 16)]
    pub batch: usize,
    /// Threads for the batch (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Only this scene: one_h1, two_h1_apart, two_h1_touch, one_g1, two_g1_apart or
    /// two_g1_touch.
    #[arg(long)]
    pub scene: Option<String>,
    /// Only this backend: rapier or articulated (default: both, in the same run).
    #[arg(long)]
    pub backend: Option<String>,
    /// rapier substeps per physics step (default 1).
    #[arg(long)]
    pub substeps: Option<usize>,
    /// PGS iterations per substep (default 4).
    #[arg(long)]
    pub pgs_iterations: Option<usize>,
    /// Print JSON lines instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Runs the benchmark and returns the report text.
pub fn bench_sim(opts: &BenchSimOpts) -> anyhow::Result<String> {
    let mut bench = BenchOptions {
        seconds: opts.seconds,
        batch: opts.batch,
        threads: opts.threads,
        ..Default::default()
    };
    if let Some(name) = &opts.scene {
        bench.scenes = StandardScene::ALL
            .into_iter()
            .filter(|s| s.name() == *name)
            .collect();
        if bench.scenes.is_empty() {
            let names: Vec<String> = StandardScene::ALL.iter().map(|s| s.name()).collect();
            bail!("unknown scene `{name}` ({})", names.join(", "));
        }
    }
    bench.backends = backends_arg(opts.backend.as_deref())?;
    if let Some(v) = opts.substeps {
        bench.config.solver.substeps = v;
    }
    if let Some(v) = opts.pgs_iterations {
        bench.config.solver.pgs_iterations = v;
    }
    let results = run_bench(&bench).context("sim benchmark")?;
    if opts.json {
        let lines: Vec<String> = results
            .iter()
            .map(serde_json::to_string)
            .collect::<Result<_, _>>()?;
        return Ok(lines.join("\n") + "\n");
    }
    let cfg = &bench.config;
    Ok(format!(
        "interplay sim benchmark (rapier3d multibody, dt {} s, decimation {}, {} substep(s), \
         {} PGS iterations; 1-s episodes from the stand pose)\n{}",
        cfg.dt,
        cfg.decimation,
        cfg.solver.substeps,
        cfg.solver.pgs_iterations,
        format_table(&results)
    ))
}

/// The backends a `--backend` argument of the bench commands names (none: both, rapier
/// first, measured in the same run).
pub(crate) fn backends_arg(name: Option<&str>) -> anyhow::Result<Vec<BackendKind>> {
    Ok(match name {
        None => vec![BackendKind::Rapier, BackendKind::Articulated],
        Some("rapier") => vec![BackendKind::Rapier],
        Some("articulated") => vec![BackendKind::Articulated],
        Some(other) => bail!("unknown backend `{other}` (rapier, articulated)"),
    })
}
