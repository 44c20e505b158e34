//! `interplay train`, `interplay grid` and `interplay report`.

use std::path::{Path, PathBuf};

use anyhow::Context;
use interplay_experiment::run::{OpenRun, RunnerError, clamp_threads, run_dir_for};
use interplay_experiment::train::train_run;
use interplay_experiment::{GridOptions, LoadedExperiment, load_grid, run_grid};

use crate::Failure;
use interplay_report::{ReportSpec, write_plots, write_report};

/// Trains one experiment (or, with `resume`, continues a killed run); returns where the run
/// went and its final evaluation. `resume`: `Some(None)` (a bare `--resume`) resumes the run
/// directory of `file` and `run_id`; `Some(Some(dir))` resumes `dir` from its own
/// `config.resolved.yaml` (`file` optional).
///
/// An unusable experiment or run directory is an input error (exit 2), whenever it is found;
/// a run that fails once started (non-finite values, a file that cannot be written, the
/// benchmark protocol) is a runtime error (exit 1).
pub(crate) fn train(
    file: Option<&Path>,
    overrides: &[String],
    run_id: Option<&str>,
    resume: Option<Option<&Path>>,
    force: bool,
) -> Result<String, Failure> {
    let (exp, dir) = experiment_and_dir(file, overrides, run_id, resume).map_err(Failure::input)?;
    // A benchmark task file trains on its train split and ends with the task's protocol.
    let task = interplay_benchmark::runner::as_task(&exp).map_err(Failure::input)?;
    let exp = task.as_ref().map_or(exp, |t| t.train.clone());
    let how = OpenRun {
        resume: resume.is_some(),
        force,
    };
    let progress = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(clamp_threads(exp.experiment.run.threads))
        .build()
        .map_err(Failure::runtime)?;
    // The experiment validated above; only now is the run directory touched.
    let (mut summary, _lock) = pool
        .install(|| train_run(&exp, &dir, how, progress))
        .map_err(runner_failure)?;
    if let Some(t) = &task {
        let result = pool
            .install(|| interplay_benchmark::runner::evaluate_run(t, &dir))
            .map_err(Failure::runtime)?;
        if let Some(obj) = summary.as_object_mut() {
            let all = serde_json::to_value(&result.report.all).map_err(Failure::runtime)?;
            obj.insert("benchmark".into(), all);
        }
    }
    // The run's report (before/after table, per category) after the summary.
    let report = summary
        .get("report")
        .and_then(serde_json::Value::as_str)
        .and_then(|p| std::fs::read_to_string(p).ok())
        .unwrap_or_default();
    let summary = serde_json::to_string_pretty(&summary).map_err(Failure::runtime)?;
    Ok(format!(
        "run directory: {}\n{summary}\n\n{report}",
        dir.display()
    ))
}

/// The experiment to train and its run directory.
fn experiment_and_dir(
    file: Option<&Path>,
    overrides: &[String],
    run_id: Option<&str>,
    resume: Option<Option<&Path>>,
) -> anyhow::Result<(LoadedExperiment, PathBuf)> {
    match (file, resume) {
        (_, Some(Some(d))) => {
            let cfg = d.join("config.resolved.yaml");
            if !cfg.is_file() {
                anyhow::bail!(
                    "{}: not a run directory (no config.resolved.yaml)",
                    d.display()
                );
            }
            let exp = match file {
                Some(f) => interplay_experiment::load(f, overrides)?,
                None => interplay_experiment::load_run(d, overrides)?,
            };
            Ok((exp, d.to_owned()))
        }
        (Some(f), _) => {
            let exp = interplay_experiment::load(f, overrides)?;
            let dir = run_dir_for(&exp, run_id)?;
            Ok((exp, dir))
        }
        (None, _) => anyhow::bail!("give an experiment YAML, or --resume <run-dir>"),
    }
}

/// A failed run, classified: its experiment or run directory being unusable is an input
/// error; anything else happened while the run ran.
fn runner_failure(error: RunnerError) -> Failure {
    let input = error.is_input();
    let error = anyhow::anyhow!("{error}");
    if input {
        Failure::input(error)
    } else {
        Failure::runtime(error)
    }
}

/// What `interplay grid` prints, and how many cells failed (dry run: were invalid).
pub struct GridText {
    /// One line per cell (and the report table after a run).
    pub text: String,
    /// Cells in the grid.
    pub cells: usize,
    /// Cells that failed or (dry run) did not validate.
    pub failed: usize,
}

/// Lists (dry run) or runs a grid; returns one line per cell.
pub fn grid(
    file: &Path,
    overrides: &[String],
    dry_run: bool,
    workers: usize,
    force: bool,
) -> anyhow::Result<GridText> {
    let grid = load_grid(file, overrides)?;
    let mut out = format!("grid `{}`: {} cells\n", grid.spec.name, grid.cells.len());
    let mut failed = 0;
    if dry_run {
        for cell in &grid.cells {
            let check = match grid.load_cell(cell) {
                Ok(_) => "ok".to_string(),
                Err(e) => {
                    failed += 1;
                    format!("INVALID: {e}")
                }
            };
            out.push_str(&format!("  {:<48} {check}\n", cell.id));
        }
        return Ok(GridText {
            text: out,
            cells: grid.cells.len(),
            failed,
        });
    }
    let options = GridOptions {
        workers,
        threads: 0,
        force,
    };
    let outcomes = run_grid(&grid, &interplay_benchmark::BenchmarkRunner, &options);
    for o in &outcomes {
        failed += usize::from(o.status == "failed");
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
    Ok(GridText {
        text: out,
        cells: grid.cells.len(),
        failed,
    })
}

/// Writes `<grid>.report.md` / `.csv` and the `.curves.png` / `.success.png` (and, with
/// held-out clips, `.test_success.png`) plots beside a grid summary and returns the Markdown.
/// `first` is the grid YAML, the grid's output folder (holding one `<grid>.grid.json`) or the
/// summary itself; with `summary`, `first` is the grid YAML.
pub fn report(first: &Path, summary: Option<&Path>) -> anyhow::Result<String> {
    let (spec, summary) = match summary {
        Some(s) => (load_grid(first, &[])?.spec.report, s.to_owned()),
        // The grid file alone: its summary is where `interplay grid` wrote it.
        None if is_yaml(first) => {
            let grid = load_grid(first, &[])?;
            let s = interplay_experiment::run::grid_summary_path(&grid)?;
            if !s.is_file() {
                anyhow::bail!(
                    "{}: no summary at {} (run `interplay grid {}` first)",
                    first.display(),
                    s.display(),
                    first.display()
                );
            }
            (grid.spec.report, s)
        }
        None => {
            let s = find_summary(first)?;
            (spec_of_summary(&s), s)
        }
    };
    let table =
        write_report(&summary, &spec).with_context(|| format!("reading {}", summary.display()))?;
    let plots =
        write_plots(&summary, &spec).with_context(|| format!("plotting {}", summary.display()))?;
    let test = plots
        .test_success
        .map(|p| format!(", {}", p.display()))
        .unwrap_or_default();
    Ok(format!(
        "{}\nplots: {}, {}{test}\n",
        table.to_markdown(),
        plots.curves.display(),
        plots.success.display()
    ))
}

fn is_yaml(path: &Path) -> bool {
    path.is_file()
        && path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e == "yaml" || e == "yml")
}

fn find_summary(path: &Path) -> anyhow::Result<std::path::PathBuf> {
    if !path.is_dir() {
        return Ok(path.to_owned());
    }
    let found: Vec<_> = std::fs::read_dir(path)
        .with_context(|| format!("cannot read {}", path.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.to_str().is_some_and(|s| s.ends_with(".grid.json")))
        .collect();
    match found.as_slice() {
        [one] => Ok(one.clone()),
        [] => anyhow::bail!(
            "{}: no <grid>.grid.json here (run `interplay grid` first)",
            path.display()
        ),
        _ => anyhow::bail!(
            "{}: several grid summaries; name one: {}",
            path.display(),
            found
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// The `report:` section of the grid file a summary names (default if it cannot be read).
fn spec_of_summary(summary: &Path) -> ReportSpec {
    let file = std::fs::read_to_string(summary)
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|v| v.get("file")?.as_str().map(std::path::PathBuf::from));
    file.and_then(|f| load_grid(&f, &[]).ok())
        .map(|g| g.spec.report)
        .unwrap_or_default()
}
