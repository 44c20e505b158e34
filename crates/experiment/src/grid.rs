//! Experiment grids: experiments × sweep axes × seeds, expanded into cells.
//!
//! A grid file:
//! ```yaml
//! name: table3
//! experiments: [../ablations/vanilla.yaml, ../presets/harmanoid.yaml]  # relative to this file
//! seeds: [0, 1, 2]             # empty or absent: each experiment's own run.seeds
//! axes:                        # optional sweep axes, dotted key → values (a product)
//!   learner.ppo.network.critic_input: [local, centralized]
//! set: ["run.threads=1"]       # overrides applied to every cell
//! ```

use std::path::{Path, PathBuf};

use interplay_core::config::Config;
use serde::Deserialize;
use serde_json::Value;

use crate::{ExperimentError, LoadedExperiment, invalid_at as invalid};

/// The typed grid file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridSpec {
    /// Grid name; its summary is written as `<output_dir>/<name>.grid.json`.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Experiment files, relative to the grid file.
    pub experiments: Vec<PathBuf>,
    /// Seeds for every cell; empty means each experiment's `run.seeds`.
    #[serde(default)]
    pub seeds: Vec<u64>,
    /// Sweep axes: dotted key → list of values; cells take their product, in file order.
    #[serde(default)]
    pub axes: serde_json::Map<String, Value>,
    /// `KEY.PATH=VALUE` overrides applied to every cell (before the axes).
    #[serde(default)]
    pub set: Vec<String>,
    /// How `interplay report` lays out the results table.
    #[serde(default)]
    pub report: interplay_report::ReportSpec,
}

/// One grid cell: an experiment file with overrides and one seed.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    /// `<experiment name>/<run id>`, unique within the grid.
    pub id: String,
    /// The experiment file.
    pub experiment: PathBuf,
    /// Every override for this cell, in order (grid `set`, axes, then `run.seeds=[seed]`).
    pub overrides: Vec<String>,
    /// The axis values of this cell, in axis order.
    pub axis_values: Vec<(String, Value)>,
    /// The seed.
    pub seed: u64,
}

/// A loaded grid: its spec, where it came from, and its cells.
#[derive(Debug, Clone)]
pub struct Grid {
    /// The typed grid file.
    pub spec: GridSpec,
    /// The grid file.
    pub path: PathBuf,
    /// The expanded cells.
    pub cells: Vec<Cell>,
}

/// Loads a grid file and expands its cells (each experiment file is loaded for its name and seeds).
pub fn load_grid(path: &Path, overrides: &[String]) -> Result<Grid, ExperimentError> {
    let config = Config::load_with_overrides(path, overrides)?;
    let spec: GridSpec = config.deserialize()?;
    let axes = axis_lists(&spec, &config)?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut cells = Vec::new();
    for (i, rel) in spec.experiments.iter().enumerate() {
        let experiment = dir.join(rel);
        let base = crate::load_config(&experiment, &spec.set)?;
        let name = experiment_name(&base, &experiment);
        let seeds = if spec.seeds.is_empty() {
            base.deserialize::<crate::Experiment>()
                .map(|e| e.run.seeds)
                .map_err(|e| invalid(&config, &format!("experiments.{i}"), e.to_string()))?
        } else {
            spec.seeds.clone()
        };
        for combo in product(&axes) {
            for &seed in &seeds {
                cells.push(make_cell(&spec, &experiment, &name, &combo, seed));
            }
        }
    }
    ensure_unique(&cells, &config)?;
    Ok(Grid {
        spec,
        path: path.to_owned(),
        cells,
    })
}

impl Grid {
    /// Loads and validates one cell's experiment (errors stay with the cell).
    pub fn load_cell(&self, cell: &Cell) -> Result<LoadedExperiment, ExperimentError> {
        crate::load(&cell.experiment, &cell.overrides)
    }
}

fn axis_lists(
    spec: &GridSpec,
    config: &Config,
) -> Result<Vec<(String, Vec<Value>)>, ExperimentError> {
    spec.axes
        .iter()
        .map(|(key, values)| match values {
            Value::Array(v) if !v.is_empty() => Ok((key.clone(), v.clone())),
            _ => Err(invalid(
                config,
                &format!("axes.{key}"),
                "an axis needs a non-empty list of values".into(),
            )),
        })
        .collect()
}

/// Cartesian product of the axes, first axis slowest; one empty combination if no axes.
fn product(axes: &[(String, Vec<Value>)]) -> Vec<Vec<(String, Value)>> {
    let mut combos = vec![Vec::new()];
    for (key, values) in axes {
        combos = combos
            .into_iter()
            .flat_map(|combo| {
                values.iter().map(move |v| {
                    let mut next = combo.clone();
                    next.push((key.clone(), v.clone()));
                    next
                })
            })
            .collect();
    }
    combos
}

fn make_cell(
    spec: &GridSpec,
    experiment: &Path,
    name: &str,
    combo: &[(String, Value)],
    seed: u64,
) -> Cell {
    let mut overrides = spec.set.clone();
    let mut run_id = String::new();
    for (key, value) in combo {
        overrides.push(format!("{key}={value}"));
        run_id.push_str(&format!(
            "{}={}__",
            short_key(key),
            slug(&value_text(value))
        ));
    }
    overrides.push(format!("run.seeds=[{seed}]"));
    run_id.push_str(&format!("seed{seed}"));
    Cell {
        id: format!("{name}/{run_id}"),
        experiment: experiment.to_owned(),
        overrides,
        axis_values: combo.to_vec(),
        seed,
    }
}

fn experiment_name(config: &Config, path: &Path) -> String {
    match config.value().get("name").and_then(Value::as_str) {
        Some(name) => slug(name),
        None => slug(&path.file_stem().unwrap_or_default().to_string_lossy()),
    }
}

/// The last segment of a dotted key (`learner.ppo.network.critic_input` → `critic_input`), for readable run ids.
fn short_key(key: &str) -> &str {
    key.rsplit('.').next().unwrap_or(key)
}

fn value_text(value: &Value) -> String {
    match value {
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// Keeps `[A-Za-z0-9._=-]`, replaces everything else with `_` (safe as a directory name).
pub(crate) fn slug(text: &str) -> String {
    text.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "._=-".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect()
}

fn ensure_unique(cells: &[Cell], config: &Config) -> Result<(), ExperimentError> {
    let mut seen = std::collections::BTreeSet::new();
    for cell in cells {
        if !seen.insert(cell.id.as_str()) {
            let message = format!(
                "two cells share the run id `{}`: give the experiments different `name`s or use distinct axis values",
                cell.id
            );
            return Err(invalid(config, "experiments", message));
        }
    }
    Ok(())
}
