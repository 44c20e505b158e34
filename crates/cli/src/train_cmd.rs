//! `interplay train`, `interplay grid` and `interplay report`.

use std::path::Path;

use anyhow::Context;
use interplay_experiment::report::write_report;
use interplay_experiment::run::{prepare_run_dir, run_dir};
use interplay_experiment::train::{TrainRunner, train_experiment};
use interplay_experiment::{GridOptions, load_grid, run_grid};

/// Trains one experiment; returns where the run went and its final evaluation.
pub fn train(file: &Path, overrides: &[String], run_id: Option<&str>) -> anyhow::Result<String> {
    let exp = interplay_experiment::load(file, overrides)?;
    let seed = exp.experiment.run.seeds[0];
    let id = run_id.map_or_else(|| format!("seed{seed}"), str::to_owned);
    let dir = run_dir(&exp, &id);
    prepare_run_dir(&exp, &dir)
        .with_context(|| format!("cannot write run directory {}", dir.display()))?;
    let progress = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let threads = exp.experiment.run.threads;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    let summary = pool
        .install(|| train_experiment(&exp, &dir, progress))
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    Ok(format!(
        "run directory: {}\n{}\n",
        dir.display(),
        serde_json::to_string_pretty(&summary)?
    ))
}

/// Lists (dry run) or runs a grid; returns one line per cell.
pub fn grid(
    file: &Path,
    overrides: &[String],
    dry_run: bool,
    workers: usize,
    force: bool,
) -> anyhow::Result<String> {
    let grid = load_grid(file, overrides)?;
    let mut out = format!("grid `{}`: {} cells\n", grid.spec.name, grid.cells.len());
    if dry_run {
        for cell in &grid.cells {
            let check = match grid.load_cell(cell) {
                Ok(_) => "ok".to_string(),
                Err(e) => format!("INVALID: {e}"),
            };
            out.push_str(&format!("  {:<48} {check}\n", cell.id));
        }
        return Ok(out);
    }
    let options = GridOptions {
        workers,
        threads: 0,
        force,
    };
    let outcomes = run_grid(&grid, &TrainRunner, &options);
    for o in &outcomes {
        out.push_str(&format!(
            "  {:<48} {:<9} {:>8.1} s\n",
            o.id, o.status, o.seconds
        ));
    }
    if let Some(root) = outcomes
        .iter()
        .find_map(|o| o.run_dir.as_ref())
        .and_then(|d| d.parent()?.parent())
    {
        let summary = root.join(format!("{}.grid.json", grid.spec.name));
        if summary.exists() {
            let table = write_report(&summary, &grid.spec.report)?;
            out.push('\n');
            out.push_str(&table.to_markdown());
        }
    }
    Ok(out)
}

/// Writes `<grid>.report.md` / `.csv` beside a grid summary and returns the Markdown.
pub fn report(grid_file: &Path, summary: &Path) -> anyhow::Result<String> {
    let grid = load_grid(grid_file, &[])?;
    let table = write_report(summary, &grid.spec.report)
        .with_context(|| format!("reading {}", summary.display()))?;
    Ok(table.to_markdown())
}
