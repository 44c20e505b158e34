//! Metrics files: `metrics.jsonl` (one JSON object per iteration, appended) and `metrics.csv`
//! (rewritten atomically each iteration with the union of all keys seen so far as columns).

use std::collections::{BTreeMap, BTreeSet};
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::checkpoint::write_atomic;
use crate::error::{AlgoError, Result};

/// Writes metrics of successive iterations.
pub struct MetricsLogger {
    jsonl: PathBuf,
    csv: PathBuf,
    rows: Vec<BTreeMap<String, f64>>,
    keys: BTreeSet<String>,
}

impl MetricsLogger {
    /// Logger writing `metrics.jsonl` / `metrics.csv` into `dir` (created if missing).
    pub fn new(dir: &Path) -> Result<Self> {
        std::fs::create_dir_all(dir).map_err(|source| AlgoError::Io {
            path: dir.to_owned(),
            source,
        })?;
        Ok(Self {
            jsonl: dir.join("metrics.jsonl"),
            csv: dir.join("metrics.csv"),
            rows: vec![],
            keys: BTreeSet::new(),
        })
    }

    /// Records one row (`iteration` is added as a column).
    pub fn log(&mut self, iteration: u64, metrics: &BTreeMap<String, f64>) -> Result<()> {
        let mut row = metrics.clone();
        row.insert("iteration".into(), iteration as f64);
        let json = serde_json::to_string(
            &row.iter()
                .map(|(k, v)| (k, finite_or_null(*v)))
                .collect::<BTreeMap<_, _>>(),
        )
        .map_err(|e| AlgoError::Io {
            path: self.jsonl.clone(),
            source: std::io::Error::other(e),
        })?;
        let mut f = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&self.jsonl)
            .map_err(|source| AlgoError::Io {
                path: self.jsonl.clone(),
                source,
            })?;
        writeln!(f, "{json}").map_err(|source| AlgoError::Io {
            path: self.jsonl.clone(),
            source,
        })?;
        self.keys.extend(row.keys().cloned());
        self.rows.push(row);
        write_atomic(&self.csv, self.csv_text().as_bytes())
    }

    fn csv_text(&self) -> String {
        let keys: Vec<&String> = self.keys.iter().collect();
        let mut s = keys
            .iter()
            .map(|k| k.as_str())
            .collect::<Vec<_>>()
            .join(",");
        s.push('\n');
        for row in &self.rows {
            let cells: Vec<String> = keys
                .iter()
                .map(|k| row.get(*k).map_or(String::new(), |v| v.to_string()))
                .collect();
            s.push_str(&cells.join(","));
            s.push('\n');
        }
        s
    }
}

fn finite_or_null(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jsonl_appends_and_csv_grows_columns() -> Result<()> {
        let dir = tempfile::tempdir().map_err(|source| AlgoError::Io {
            path: "tmp".into(),
            source,
        })?;
        let mut log = MetricsLogger::new(dir.path())?;
        log.log(
            0,
            &BTreeMap::from([("losses/policy_loss".to_string(), 0.5)]),
        )?;
        log.log(
            1,
            &BTreeMap::from([
                ("charts/episodic_return".to_string(), -3.0),
                ("losses/policy_loss".to_string(), f64::NAN),
            ]),
        )?;
        let jsonl = std::fs::read_to_string(dir.path().join("metrics.jsonl")).expect("jsonl");
        let lines: Vec<&str> = jsonl.lines().collect();
        assert_eq!(lines[0], r#"{"iteration":0.0,"losses/policy_loss":0.5}"#);
        assert!(lines[1].contains(r#""losses/policy_loss":null"#));
        let csv = std::fs::read_to_string(dir.path().join("metrics.csv")).expect("csv");
        assert_eq!(
            csv,
            "charts/episodic_return,iteration,losses/policy_loss\n,0,0.5\n-3,1,NaN\n"
        );
        Ok(())
    }
}
