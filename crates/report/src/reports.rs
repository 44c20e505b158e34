//! Result tables from a grid run (one row per experiment × axis values, one column per
//! metric, mean ± 95 % CI over seeds, plus IQM with bootstrap intervals in the CSV), the grid's
//! curves and success bars, and the report of one trained run.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::stats::{iqm_bootstrap_ci, mean_ci95};

/// The optional `report:` section of a grid file.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReportSpec {
    /// Table title.
    #[serde(default)]
    pub title: String,
    /// Columns: dotted metric key in a run's summary → column label, in table order.
    /// Empty: every numeric metric found, sorted by key.
    #[serde(default)]
    pub columns: serde_json::Map<String, Value>,
    /// Row labels by row id (`<experiment>` or `<experiment>/<axis values>`).
    #[serde(default)]
    pub rows: serde_json::Map<String, Value>,
}

/// One aggregated cell of the table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Aggregate {
    /// Mean over completed seeds.
    pub mean: f64,
    /// 95 % CI half-width (Student t), if n ≥ 2.
    pub ci95: Option<f64>,
    /// IQM and its 95 % bootstrap interval.
    pub iqm: (f64, f64, f64),
    /// Completed seeds that reported the metric.
    pub n: usize,
}

/// A table: rows in grid order, columns in spec order.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Table {
    /// Title.
    pub title: String,
    /// `(key, label)` per column.
    pub columns: Vec<(String, String)>,
    /// Rows: id, label, failed-seed count, one aggregate per column.
    pub rows: Vec<Row>,
}

/// One table row.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// `<experiment>` or `<experiment>/<axis values>`.
    pub id: String,
    /// Display label.
    pub label: String,
    /// Seeds that failed.
    pub failed: usize,
    /// Aggregates, aligned with the table's columns.
    pub cells: Vec<Option<Aggregate>>,
}

/// Builds the table from cell outcomes (`id`, `status`, `detail` as in `<grid>.grid.json`).
pub fn build_table(spec: &ReportSpec, cells: &[Value]) -> Table {
    let mut groups: Vec<(String, Vec<&Value>, usize)> = Vec::new();
    for cell in cells {
        let id = cell.get("id").and_then(Value::as_str).unwrap_or_default();
        let row = row_id(id);
        let index = match groups.iter().position(|(r, _, _)| *r == row) {
            Some(i) => i,
            None => {
                groups.push((row, Vec::new(), 0));
                groups.len() - 1
            }
        };
        match cell.get("status").and_then(Value::as_str) {
            Some("completed" | "skipped") => groups[index].1.push(&cell["detail"]),
            _ => groups[index].2 += 1,
        }
    }
    let columns = column_list(spec, &groups);
    let rows = groups
        .into_iter()
        .map(|(id, details, failed)| {
            let cells = columns
                .iter()
                .map(|(key, _)| aggregate(&details, key))
                .collect();
            let label = spec
                .rows
                .get(&id)
                .and_then(Value::as_str)
                .unwrap_or(&id)
                .to_owned();
            Row {
                id,
                label,
                failed,
                cells,
            }
        })
        .collect();
    Table {
        title: spec.title.clone(),
        columns,
        rows,
    }
}

/// Row id of a cell id: the id without its `seed<k>` part.
fn row_id(cell_id: &str) -> String {
    let (experiment, run) = cell_id.split_once('/').unwrap_or((cell_id, ""));
    let axes: Vec<&str> = run
        .split("__")
        .filter(|p| !p.starts_with("seed") && !p.is_empty())
        .collect();
    if axes.is_empty() {
        experiment.to_owned()
    } else {
        format!("{experiment}/{}", axes.join(","))
    }
}

fn column_list(
    spec: &ReportSpec,
    groups: &[(String, Vec<&Value>, usize)],
) -> Vec<(String, String)> {
    if !spec.columns.is_empty() {
        return spec
            .columns
            .iter()
            .map(|(k, v)| (k.clone(), v.as_str().unwrap_or(k).to_owned()))
            .collect();
    }
    let mut keys = std::collections::BTreeSet::new();
    for (_, details, _) in groups {
        for d in details {
            let mut flat = BTreeMap::new();
            flatten_numbers(d, "", &mut flat);
            keys.extend(flat.into_keys());
        }
    }
    keys.into_iter().map(|k| (k.clone(), k)).collect()
}

fn flatten_numbers(value: &Value, prefix: &str, out: &mut BTreeMap<String, f64>) {
    match value {
        Value::Number(n) => {
            if let Some(x) = n.as_f64() {
                out.insert(prefix.to_owned(), x);
            }
        }
        Value::Object(map) => {
            for (k, v) in map {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten_numbers(v, &key, out);
            }
        }
        _ => {}
    }
}

fn lookup(value: &Value, dotted: &str) -> Option<f64> {
    dotted.split('.').try_fold(value, |v, k| v.get(k))?.as_f64()
}

fn aggregate(details: &[&Value], key: &str) -> Option<Aggregate> {
    let xs: Vec<f64> = details.iter().filter_map(|d| lookup(d, key)).collect();
    let ci = mean_ci95(&xs)?;
    let iqm = iqm_bootstrap_ci(&xs, 2000, 0)?;
    Some(Aggregate {
        mean: ci.mean,
        ci95: ci.half_width,
        iqm,
        n: ci.n,
    })
}

impl Table {
    /// Markdown: `mean ± ci` per cell, a seeds column, failures noted.
    pub fn to_markdown(&self) -> String {
        let mut out = String::new();
        if !self.title.is_empty() {
            out.push_str(&format!("### {}\n\n", self.title));
        }
        let labels: Vec<&str> = self.columns.iter().map(|(_, l)| l.as_str()).collect();
        out.push_str(&format!("| Method | {} | seeds |\n", labels.join(" | ")));
        out.push_str(&format!("|---|{}---|\n", "---|".repeat(labels.len())));
        for row in &self.rows {
            let cells: Vec<String> = row.cells.iter().map(format_cell).collect();
            let n = row.cells.iter().flatten().map(|a| a.n).max().unwrap_or(0);
            let seeds = if row.failed > 0 {
                format!("{n} ({} failed)", row.failed)
            } else {
                n.to_string()
            };
            out.push_str(&format!(
                "| {} | {} | {seeds} |\n",
                row.label,
                cells.join(" | ")
            ));
        }
        out.push_str("\nmean ± 95 % CI (Student t) over seeds; — = not reported.\n");
        out
    }

    /// CSV: one line per row × column with mean, CI, IQM and its bootstrap interval.
    pub fn to_csv(&self) -> String {
        let mut out = String::from("row,label,metric,mean,ci95,iqm,iqm_lo,iqm_hi,n,failed\n");
        for row in &self.rows {
            for ((key, _), cell) in self.columns.iter().zip(&row.cells) {
                let Some(a) = cell else { continue };
                let ci = a.ci95.map_or(String::new(), |c| c.to_string());
                out.push_str(&format!(
                    "{},{},{},{},{},{},{},{},{},{}\n",
                    csv_field(&row.id),
                    csv_field(&row.label),
                    csv_field(key),
                    a.mean,
                    ci,
                    a.iqm.0,
                    a.iqm.1,
                    a.iqm.2,
                    a.n,
                    row.failed
                ));
            }
        }
        out
    }
}

fn format_cell(cell: &Option<Aggregate>) -> String {
    match cell {
        None => "—".into(),
        Some(a) => match a.ci95 {
            Some(ci) => format!("{} ± {}", round3(a.mean), round3(ci)),
            None => round3(a.mean),
        },
    }
}

/// Three significant decimals for small numbers, one decimal for large ones.
fn round3(x: f64) -> String {
    if x.abs() >= 100.0 {
        format!("{x:.1}")
    } else {
        format!("{x:.3}")
    }
}

fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_owned()
    }
}

/// A grid's `<grid>.grid.json`.
fn read_summary(summary_path: &Path) -> std::io::Result<Value> {
    let text = std::fs::read_to_string(summary_path)?;
    serde_json::from_str(&text).map_err(|e| {
        std::io::Error::other(format!(
            "{}: not a grid summary: {e}",
            summary_path.display()
        ))
    })
}

/// Reads `<grid>.grid.json` and writes `report.md` and `report.csv` beside it (atomically).
pub fn write_report(summary_path: &Path, spec: &ReportSpec) -> std::io::Result<Table> {
    let summary = read_summary(summary_path)?;
    let cells = summary
        .get("cells")
        .and_then(Value::as_array)
        .cloned()
        .unwrap_or_default();
    let table = build_table(spec, &cells);
    let stem = summary_path
        .file_name()
        .and_then(|n| n.to_str())
        .and_then(|n| n.strip_suffix(".grid.json"))
        .unwrap_or("grid");
    let dir = summary_path.parent().unwrap_or(Path::new("."));
    interplay_core::io::write_atomic(dir.join(format!("{stem}.report.md")), table.to_markdown())?;
    interplay_core::io::write_atomic(dir.join(format!("{stem}.report.csv")), table.to_csv())?;
    Ok(table)
}

/// The PNG plots of a grid run, written beside its summary.
#[derive(Debug, Clone, PartialEq)]
pub struct Plots {
    /// `<stem>.curves.png`: episodic return vs env steps, mean ± 95 % CI over seeds per row.
    pub curves: std::path::PathBuf,
    /// `<stem>.success.png`: success rate per category (final evaluation), mean ± 95 % CI.
    pub success: std::path::PathBuf,
    /// `<stem>.test_success.png`: the same on the held-out clips (`test_eval.json`), when
    /// any run has them.
    pub test_success: Option<std::path::PathBuf>,
}

/// Reads the runs of `<grid>.grid.json` (their `metrics.jsonl` and `eval.json`) and writes
/// the learning-curve and per-category success plots beside the summary.
pub fn write_plots(summary_path: &Path, spec: &ReportSpec) -> std::io::Result<Plots> {
    let summary = read_summary(summary_path)?;
    let root = summary_path.parent().unwrap_or(Path::new("."));
    let groups = run_groups(&summary, root);
    let label = |id: &str| {
        spec.rows
            .get(id)
            .and_then(Value::as_str)
            .unwrap_or(id)
            .to_owned()
    };
    let curves: Vec<crate::plot::Curve> = groups
        .iter()
        .map(|(id, dirs)| crate::plot::Curve {
            label: label(id),
            points: mean_curve(&dirs.iter().map(|d| read_curve(d)).collect::<Vec<_>>()),
        })
        .collect();
    let stem = summary_path
        .file_name()
        .and_then(|n| n.to_str())
        .and_then(|n| n.strip_suffix(".grid.json"))
        .unwrap_or("grid");
    let title = if spec.title.is_empty() {
        stem
    } else {
        &spec.title
    };
    let chart = crate::plot::line_chart(title, "env steps", "episodic return", &curves, (720, 420));
    let curves_png = root.join(format!("{stem}.curves.png"));
    chart.save_png(&curves_png).map_err(std::io::Error::other)?;
    let bar_png = |bars: &crate::plot::Bars, y_label: &str, png: &Path| {
        let chart = crate::plot::bar_chart(title, y_label, bars, 1.0, (720, 420));
        chart.save_png(png).map_err(std::io::Error::other)
    };
    let success = root.join(format!("{stem}.success.png"));
    bar_png(
        &success_bars(&groups, &label, "eval.json"),
        "success rate",
        &success,
    )?;
    let held_out = success_bars(&groups, &label, "test_eval.json");
    let test_success = if held_out.groups.is_empty() {
        None
    } else {
        let png = root.join(format!("{stem}.test_success.png"));
        bar_png(&held_out, "success rate (held-out clips)", &png)?;
        Some(png)
    };
    Ok(Plots {
        curves: curves_png,
        success,
        test_success,
    })
}

/// Completed runs grouped by row id, in grid order: `(row id, run directories)`.
fn run_groups(summary: &Value, root: &Path) -> Vec<(String, Vec<std::path::PathBuf>)> {
    let mut groups: Vec<(String, Vec<std::path::PathBuf>)> = Vec::new();
    let cells = summary.get("cells").and_then(Value::as_array);
    for cell in cells.into_iter().flatten() {
        let ok = matches!(
            cell.get("status").and_then(Value::as_str),
            Some("completed" | "skipped")
        );
        let (Some(id), Some(dir)) = (
            cell.get("id").and_then(Value::as_str),
            cell.get("run_dir").and_then(Value::as_str),
        ) else {
            continue;
        };
        if !ok {
            continue;
        }
        let row = row_id(id);
        let dir = locate_run(Path::new(dir), root);
        match groups.iter_mut().find(|(r, _)| *r == row) {
            Some((_, v)) => v.push(dir),
            None => groups.push((row, vec![dir])),
        }
    }
    groups
}

/// A run directory as recorded, or (when the grid folder was moved or the path is relative
/// to another working directory) `<root>/<experiment>/<run>`.
fn locate_run(dir: &Path, root: &Path) -> std::path::PathBuf {
    if dir.is_dir() {
        return dir.to_owned();
    }
    let mut tail: Vec<_> = dir.components().rev().take(2).collect();
    tail.reverse();
    tail.iter().fold(root.to_owned(), |p, c| p.join(c))
}

/// `(iteration, env steps, episodic return)` per logged iteration that has a return. The
/// return is the curriculum-free one (`charts/episodic_return_unscaled`: every reward term at
/// its configured weight) where the run logged it, so curves stay comparable while a
/// curriculum rescales the reward terms and across runs with and without one.
pub fn read_curve(run_dir: &Path) -> Vec<(u64, f64, f64)> {
    let Ok(text) = std::fs::read_to_string(run_dir.join("metrics.jsonl")) else {
        return Vec::new();
    };
    text.lines()
        .filter_map(|l| serde_json::from_str::<Value>(l).ok())
        .filter_map(|v| {
            let it = v.get("iteration")?.as_f64()? as u64;
            let steps = v.get("charts/global_step")?.as_f64()?;
            let ret = v
                .get("charts/episodic_return_unscaled")
                .or_else(|| v.get("charts/episodic_return"))?
                .as_f64()?;
            Some((it, steps, ret))
        })
        .collect()
}

/// Mean over seeds at every iteration all seeds logged, x = mean env steps there, with the
/// 95 % CI band where there are at least two seeds.
pub fn mean_curve(seeds: &[Vec<(u64, f64, f64)>]) -> Vec<crate::plot::CurvePoint> {
    let mut iters: BTreeMap<u64, (Vec<f64>, Vec<f64>)> = BTreeMap::new();
    for run in seeds {
        for (it, steps, ret) in run {
            let e = iters.entry(*it).or_default();
            e.0.push(*steps);
            e.1.push(*ret);
        }
    }
    iters
        .values()
        .filter(|(_, r)| r.len() == seeds.len())
        .filter_map(|(steps, rets)| {
            let ci = mean_ci95(rets)?;
            let x = steps.iter().sum::<f64>() / steps.len() as f64;
            let band = ci.half_width.map(|h| (ci.mean - h, ci.mean + h));
            Some((x, ci.mean, band))
        })
        .collect()
}

/// Success per category of every row, from each run's evaluation file `file`.
fn success_bars(
    groups: &[(String, Vec<std::path::PathBuf>)],
    label: &dyn Fn(&str) -> String,
    file: &str,
) -> crate::plot::Bars {
    let per_run: Vec<Vec<BTreeMap<String, f64>>> = groups
        .iter()
        .map(|(_, dirs)| dirs.iter().map(|d| category_success(d, file)).collect())
        .collect();
    let categories: std::collections::BTreeSet<String> = per_run
        .iter()
        .flatten()
        .flat_map(|m| m.keys().cloned())
        .collect();
    let groups_out: Vec<String> = categories.into_iter().collect();
    let series = groups
        .iter()
        .zip(&per_run)
        .map(|((id, _), runs)| {
            let values = groups_out
                .iter()
                .map(|cat| {
                    let xs: Vec<f64> = runs.iter().filter_map(|m| m.get(cat).copied()).collect();
                    mean_ci95(&xs).map(|c| (c.mean, c.half_width))
                })
                .collect();
            (label(id), values)
        })
        .collect();
    crate::plot::Bars {
        groups: groups_out,
        series,
    }
}

/// `per_category.<cat>.success_rate` of a run's evaluation file (`eval.json`,
/// `test_eval.json`).
fn category_success(run_dir: &Path, file: &str) -> BTreeMap<String, f64> {
    let Some(v) = std::fs::read_to_string(run_dir.join(file))
        .ok()
        .and_then(|t| serde_json::from_str::<Value>(&t).ok())
    else {
        return BTreeMap::new();
    };
    v.get("per_category")
        .and_then(Value::as_object)
        .map(|m| {
            m.iter()
                .filter_map(|(k, s)| Some((k.clone(), s.get("success_rate")?.as_f64()?)))
                .collect()
        })
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn cell(id: &str, status: &str, succ: f64) -> Value {
        json!({"id": id, "status": status, "detail": {"eval": {"success_rate": succ, "mpjpe": 100.0 * succ}}})
    }

    #[test]
    fn rows_group_seeds_and_columns_follow_the_spec() {
        let cells = vec![
            cell("harmanoid/seed0", "completed", 0.9),
            cell("harmanoid/seed1", "completed", 0.8),
            cell("harmanoid/seed2", "skipped", 1.0),
            cell("vanilla/critic=local__seed0", "completed", 0.5),
            cell("vanilla/critic=local__seed1", "failed", 0.0),
        ];
        let spec = ReportSpec {
            title: "Table 3".into(),
            columns: [("eval.success_rate".to_string(), json!("Succ"))]
                .into_iter()
                .collect(),
            rows: [("harmanoid".to_string(), json!("Harmanoid (ours)"))]
                .into_iter()
                .collect(),
        };
        let table = build_table(&spec, &cells);
        assert_eq!(table.rows.len(), 2);
        assert_eq!(table.rows[0].label, "Harmanoid (ours)");
        assert_eq!(table.rows[1].id, "vanilla/critic=local");
        assert_eq!(table.rows[1].failed, 1);
        let a = table.rows[0].cells[0].as_ref().unwrap();
        assert!((a.mean - 0.9).abs() < 1e-12 && a.n == 3);
        // s = 0.1, t(0.975, 2) = 4.3027 → 0.1 · 4.3027 / √3.
        assert!((a.ci95.unwrap() - 0.1 * 4.302_653 / 3f64.sqrt()).abs() < 1e-5);
        let md = table.to_markdown();
        assert!(
            md.contains("| Harmanoid (ours) | 0.900 ± 0.248 | 3 |"),
            "{md}"
        );
        assert!(
            md.contains("| vanilla/critic=local | 0.500 | 1 (1 failed) |"),
            "{md}"
        );
        let csv = table.to_csv();
        assert_eq!(csv.lines().count(), 3, "{csv}");
    }

    #[test]
    fn without_columns_every_numeric_metric_is_a_column() {
        let table = build_table(&ReportSpec::default(), &[cell("a/seed0", "completed", 0.5)]);
        let keys: Vec<&str> = table.columns.iter().map(|(k, _)| k.as_str()).collect();
        assert_eq!(keys, vec!["eval.mpjpe", "eval.success_rate"]);
    }

    #[test]
    fn mean_curve_averages_seeds_at_shared_iterations() {
        let a = vec![(1, 100.0, 1.0), (2, 200.0, 3.0), (3, 300.0, 9.0)];
        let b = vec![(1, 100.0, 3.0), (2, 200.0, 5.0)];
        let c = mean_curve(&[a, b]);
        assert_eq!(c.len(), 2, "iteration 3 has one seed only");
        // Two seeds 1 and 3: mean 2, sd √2, t(0.975, 1) = 12.706 → half width 12.706.
        assert_eq!((c[0].0, c[0].1), (100.0, 2.0));
        let (lo, hi) = c[0].2.expect("band");
        assert!(
            (hi - 2.0 - 12.706_204_736).abs() < 1e-6 && (2.0 - lo - 12.706_204_736).abs() < 1e-6
        );
        assert_eq!((c[1].0, c[1].1), (200.0, 4.0));
    }

    #[test]
    fn curves_prefer_the_curriculum_free_return() {
        let dir = tempfile::tempdir().expect("tmp");
        let rows = concat!(
            "{\"iteration\":1,\"charts/global_step\":10,\"charts/episodic_return\":5,",
            "\"charts/episodic_return_unscaled\":7}\n",
            "{\"iteration\":2,\"charts/global_step\":20,\"charts/episodic_return\":6}\n",
            "{\"iteration\":3,\"charts/global_step\":30}\n",
        );
        std::fs::write(dir.path().join("metrics.jsonl"), rows).expect("metrics");
        assert_eq!(
            read_curve(dir.path()),
            vec![(1, 10.0, 7.0), (2, 20.0, 6.0)],
            "unscaled where logged, else the return; rows without one are skipped"
        );
    }

    #[test]
    fn a_run_report_tables_before_and_after_and_the_ends_of_the_curve() {
        let dir = tempfile::tempdir().expect("tmp");
        let eval = json!({
            "initial": {"success_rate": 0.5, "g_mpjpe_mm": 178.24, "contact_f1": null},
            "final": {"success_rate": 1.0, "g_mpjpe_mm": 159.0, "contact_f1": 0.04},
            "per_category": {"handshake": {"episodes": 4, "success_rate": 1.0}},
            "videos": ["videos/handshake_00.gif"],
            "initial_episodes": [{"clip": "handshake_00", "agents": [
                {"termination": "anchor_height", "steps": 83, "seconds": 1.66},
                {"termination": null, "steps": 83, "seconds": 1.66}]}],
            "episodes": [{"clip": "handshake_00", "agents": [
                {"termination": null, "steps": 199, "seconds": 3.98},
                {"termination": null, "steps": 199, "seconds": 3.98}]}],
        });
        std::fs::write(dir.path().join("eval.json"), eval.to_string()).expect("eval");
        // 20 rows: returns 1..=20; the first and last tenth are rows 1-2 and 19-20.
        let rows: String = (1..=20)
            .map(|i| format!("{{\"iteration\":{i},\"charts/global_step\":{},\"charts/episodic_return\":{i},\"env/episode/fell\":{}}}\n", i * 10, 1.0 / i as f64))
            .collect();
        std::fs::write(dir.path().join("metrics.jsonl"), rows).expect("metrics");
        let r = write_run_report(dir.path(), "qs").expect("report");
        let t = &r.text;
        assert!(t.contains("| Succ ↑ | 0.500 | 1.000 |"), "{t}");
        assert!(t.contains("| E_g-MPJPE (mm) ↓ | 178.2 | 159.0 |"), "{t}");
        assert!(t.contains("| Contact F1 ↑ | — | 0.040 |"), "{t}");
        assert!(
            t.contains("| training return | 1.500 (first iterations) | 19.500 (last iterations) |"),
            "{t}"
        );
        assert!(t.contains("| handshake | 4 | 1.000 |"), "{t}");
        assert!(t.contains("[videos/handshake_00.gif]"), "{t}");
        // Before: agent 0 fell, its partner was cut off; after: both went through.
        assert!(
            t.contains("| 0 | handshake_00 | **anchor_height** at 1.66 s | cut off at 1.66 s |"),
            "{t}"
        );
        assert!(
            t.contains("| 0 | handshake_00 | through (3.98 s) | through (3.98 s) |"),
            "{t}"
        );
        assert_eq!(read_series(dir.path(), "env/episode/fell")[3], (4, 0.25));
        let diag = std::fs::read(dir.path().join("diagnostics.png")).expect("diagnostics");
        assert_eq!(&diag[1..4], b"PNG");
        assert_eq!(std::fs::read_to_string(&r.markdown).expect("md"), *t);
        let png = std::fs::read(&r.curves).expect("png");
        assert_eq!(&png[1..4], b"PNG");
        assert!(
            write_run_report(&dir.path().join("none"), "qs").is_err(),
            "no eval.json"
        );
    }
}

/// What [`write_run_report`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct RunReport {
    /// `report.md`: before/after evaluation, per-category results, the learning curve.
    pub markdown: std::path::PathBuf,
    /// `curves.png`: episodic return against env steps.
    pub curves: std::path::PathBuf,
    /// The Markdown text.
    pub text: String,
}

/// The evaluation metrics of a run's report: summary key and label (with the better direction).
const RUN_METRICS: [(&str, &str); 7] = [
    ("success_rate", "Succ ↑"),
    ("robot_success_rate", "Robot succ ↑"),
    ("g_mpjpe_mm", "E_g-MPJPE (mm) ↓"),
    ("mpjpe_mm", "E_MPJPE (mm) ↓"),
    ("acc_mm_per_frame2", "E_acc (mm/frame²) ↓"),
    ("vel_mm_per_frame", "E_vel (mm/frame) ↓"),
    ("contact_f1", "Contact F1 ↑"),
];

/// Writes `report.md` and `curves.png` into a trained run directory from its `eval.json`
/// and `metrics.jsonl`: the deterministic evaluation before and after training, the final
/// results per category, and the training return at the start and end of the curve (mean of
/// the first and last tenth of the logged iterations).
pub fn write_run_report(run_dir: &Path, title: &str) -> std::io::Result<RunReport> {
    let eval_path = run_dir.join("eval.json");
    let eval: Value = serde_json::from_str(&std::fs::read_to_string(&eval_path)?)
        .map_err(|e| std::io::Error::other(format!("{}: {e}", eval_path.display())))?;
    let curve = read_curve(run_dir);
    let mut md = format!("# {title}\n\nRun directory: `{}`\n\n", run_dir.display());
    md.push_str("| metric | before training | after training |\n|---|---|---|\n");
    for (key, label) in RUN_METRICS {
        let cell = |section: &str| {
            eval[section]
                .get(key)
                .and_then(Value::as_f64)
                .map_or("—".into(), round3)
        };
        md.push_str(&format!(
            "| {label} | {} | {} |\n",
            cell("initial"),
            cell("final")
        ));
    }
    if let Some((first, last)) = curve_ends(&curve) {
        md.push_str(&format!(
            "| training return | {} (first iterations) | {} (last iterations) |\n",
            round3(first),
            round3(last)
        ));
    }
    md.push_str("\nFinal evaluation per category:\n\n| category | episodes |");
    let cats = eval["per_category"]
        .as_object()
        .cloned()
        .unwrap_or_default();
    md.push_str(
        &RUN_METRICS
            .iter()
            .map(|(_, l)| format!(" {l} |"))
            .collect::<String>(),
    );
    md.push_str(&format!(
        "\n|---|---|{}\n",
        "---|".repeat(RUN_METRICS.len())
    ));
    for (cat, s) in &cats {
        let n = s.get("episodes").and_then(Value::as_u64).unwrap_or(0);
        md.push_str(&format!("| {cat} | {n} |"));
        for (key, _) in RUN_METRICS {
            let v = s
                .get(key)
                .and_then(Value::as_f64)
                .map_or("—".into(), round3);
            md.push_str(&format!(" {v} |"));
        }
        md.push('\n');
    }
    for (section, label) in [
        ("initial_episodes", "before training"),
        ("episodes", "after training"),
    ] {
        md.push_str(&terminations_table(&eval[section], label));
    }
    md.push_str("\n![episodic return](curves.png)\n");
    md.push_str("\n![falls and curriculum per iteration](diagnostics.png)\n");
    let videos: Vec<&str> = eval["videos"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(Value::as_str)
        .collect();
    if !videos.is_empty() {
        md.push_str("\nVideos of the final evaluation:\n\n");
        for v in videos {
            md.push_str(&format!("- [{v}]({v})\n"));
        }
    }
    let curves = run_dir.join("curves.png");
    let points = mean_curve(&[curve]);
    let chart = crate::plot::line_chart(
        title,
        "env steps",
        "episodic return",
        &[crate::plot::Curve {
            label: "training".into(),
            points,
        }],
        (720, 420),
    );
    chart.save_png(&curves).map_err(std::io::Error::other)?;
    diagnostics_chart(run_dir, title)
        .save_png(&run_dir.join("diagnostics.png"))
        .map_err(std::io::Error::other)?;
    let markdown = run_dir.join("report.md");
    interplay_core::io::write_atomic(&markdown, &md)?;
    Ok(RunReport {
        markdown,
        curves,
        text: md,
    })
}

/// How each evaluated episode ended per robot, as a Markdown table ("" without episodes).
fn terminations_table(episodes: &Value, label: &str) -> String {
    let Some(list) = episodes.as_array().filter(|l| !l.is_empty()) else {
        return String::new();
    };
    let agents = list
        .iter()
        .filter_map(|e| e["agents"].as_array().map(Vec::len))
        .max()
        .unwrap_or(0);
    let mut md = format!("\nHow each evaluation episode ended, {label}:\n\n| episode | clip |");
    md.push_str(
        &(0..agents)
            .map(|a| format!(" humanoid_{a} |"))
            .collect::<String>(),
    );
    md.push_str(&format!("\n|---|---|{}\n", "---|".repeat(agents)));
    for (i, e) in list.iter().enumerate() {
        md.push_str(&format!("| {i} | {} |", e["clip"].as_str().unwrap_or("?")));
        let agents = e["agents"].as_array().map(Vec::as_slice).unwrap_or(&[]);
        // A robot whose partner terminated is cut off, not through the clip.
        let partner_failed = agents.iter().any(|a| a["termination"].is_string());
        for a in agents {
            let t = a["seconds"].as_f64().unwrap_or(f64::NAN);
            match a["termination"].as_str() {
                Some(reason) => md.push_str(&format!(" **{reason}** at {t:.2} s |")),
                None if partner_failed => md.push_str(&format!(" cut off at {t:.2} s |")),
                None => md.push_str(&format!(" through ({t:.2} s) |")),
            }
        }
        md.push('\n');
    }
    md
}

/// `(iteration, value)` of one metric in `metrics.jsonl`, for the rows that logged it.
pub fn read_series(run_dir: &Path, key: &str) -> Vec<(u64, f64)> {
    let Ok(text) = std::fs::read_to_string(run_dir.join("metrics.jsonl")) else {
        return Vec::new();
    };
    text.lines()
        .filter_map(|l| serde_json::from_str::<Value>(l).ok())
        .filter_map(|v| Some((v.get("iteration")?.as_f64()? as u64, v.get(key)?.as_f64()?)))
        .collect()
}

/// The training diagnostics per iteration: the fraction of agent-episodes that ended in a
/// termination (falls), and the curriculum's tracking and interaction scales.
fn diagnostics_chart(run_dir: &Path, title: &str) -> crate::plot::Canvas {
    let series = [
        ("env/episode/fell", "fall fraction"),
        ("curriculum/tracking_scale", "tracking scale"),
        ("curriculum/interaction_scale", "interaction scale"),
    ];
    let curves: Vec<crate::plot::Curve> = series
        .iter()
        .map(|(key, label)| crate::plot::Curve {
            label: (*label).into(),
            points: read_series(run_dir, key)
                .into_iter()
                .map(|(it, v)| (it as f64, v, None))
                .collect(),
        })
        .filter(|c| !c.points.is_empty())
        .collect();
    crate::plot::line_chart(
        &format!("{title}: falls and curriculum"),
        "iteration",
        "fraction / scale",
        &curves,
        (720, 420),
    )
}

/// Mean training return over the first and the last tenth (at least one row) of a curve.
fn curve_ends(curve: &[(u64, f64, f64)]) -> Option<(f64, f64)> {
    if curve.is_empty() {
        return None;
    }
    let k = (curve.len() / 10).max(1);
    let mean = |rows: &[(u64, f64, f64)]| rows.iter().map(|r| r.2).sum::<f64>() / rows.len() as f64;
    Some((mean(&curve[..k]), mean(&curve[curve.len() - k..])))
}
