//! Result tables from a grid run: one row per experiment × axis values, one column
//! per metric, mean ± 95 % CI over seeds (plus IQM with bootstrap intervals in the CSV).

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

/// Reads `<grid>.grid.json` and writes `report.md` and `report.csv` beside it (atomically).
pub fn write_report(summary_path: &Path, spec: &ReportSpec) -> std::io::Result<Table> {
    let text = std::fs::read_to_string(summary_path)?;
    let summary: Value = serde_json::from_str(&text).map_err(|e| {
        std::io::Error::other(format!(
            "{}: not a grid summary: {e}",
            summary_path.display()
        ))
    })?;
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
}
