//! Metrics files: `metrics.jsonl` (one JSON object per iteration, appended) and `metrics.csv`
//! (written by the `csv` crate, so a metric name with a comma, quote or newline is quoted;
//! one row appended per iteration, and the file rewritten atomically only when a new metric
//! appears, since its columns are the union of all keys seen so far).
//! [`MetricsLogger::resume`] keeps the rows of a previous (killed) run up to a checkpoint's
//! iteration and drops the rest, including a partial last line.

use std::collections::{BTreeMap, BTreeSet};
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::checkpoint::write_atomic;
use crate::error::{AlgoError, Result};

/// Columns of `metrics.csv`, in file order.
type Columns = Vec<String>;

/// Writes metrics of successive iterations.
pub struct MetricsLogger {
    jsonl: PathBuf,
    csv: PathBuf,
    rows: Vec<BTreeMap<String, f64>>,
    keys: BTreeSet<String>,
    /// The columns `metrics.csv` has on disk.
    written: Columns,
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
            written: Columns::new(),
        })
    }

    /// Logger continuing the files in `dir` after iteration `iteration`: rows of `metrics.jsonl`
    /// with `iteration <= iteration` are kept (reading stops at the first line that does not
    /// parse, e.g. one cut by a kill), everything after is dropped, and both files are
    /// rewritten atomically. `iteration == 0` starts empty files.
    pub fn resume(dir: &Path, iteration: u64) -> Result<Self> {
        let mut log = Self::new(dir)?;
        let text = match std::fs::read_to_string(&log.jsonl) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
            Err(source) => {
                return Err(AlgoError::Io {
                    path: log.jsonl.clone(),
                    source,
                });
            }
        };
        let mut kept = String::new();
        for line in text.lines() {
            let Ok(row) = serde_json::from_str::<BTreeMap<String, Option<f64>>>(line) else {
                break;
            };
            match row.get("iteration").copied().flatten() {
                Some(it) if it <= iteration as f64 => {}
                _ => break,
            }
            let row: BTreeMap<String, f64> = row
                .into_iter()
                .map(|(k, v)| (k, v.unwrap_or(f64::NAN)))
                .collect();
            kept.push_str(line);
            kept.push('\n');
            log.keys.extend(row.keys().cloned());
            log.rows.push(row);
        }
        write_atomic(&log.jsonl, kept.as_bytes())?;
        log.rewrite_csv()?;
        Ok(log)
    }

    /// Rows held (those of this run, including kept ones of a resumed run).
    pub fn rows(&self) -> &[BTreeMap<String, f64>] {
        &self.rows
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
        if self.keys.len() == self.written.len() {
            self.append_csv_row()
        } else {
            self.rewrite_csv()
        }
    }

    fn csv_err(&self, e: csv::Error) -> AlgoError {
        AlgoError::Io {
            path: self.csv.clone(),
            source: std::io::Error::other(e),
        }
    }

    fn record(columns: &[String], row: &BTreeMap<String, f64>) -> Vec<String> {
        columns
            .iter()
            .map(|k| row.get(k).map_or(String::new(), |v| v.to_string()))
            .collect()
    }

    /// Appends the newest row (the columns are unchanged).
    fn append_csv_row(&self) -> Result<()> {
        let Some(row) = self.rows.last() else {
            return Ok(());
        };
        let file = std::fs::OpenOptions::new()
            .append(true)
            .open(&self.csv)
            .map_err(|source| AlgoError::Io {
                path: self.csv.clone(),
                source,
            })?;
        let mut w = csv::Writer::from_writer(file);
        w.write_record(Self::record(&self.written, row))
            .map_err(|e| self.csv_err(e))?;
        w.flush().map_err(|source| AlgoError::Io {
            path: self.csv.clone(),
            source,
        })
    }

    /// Writes the whole file with the current columns (atomically).
    fn rewrite_csv(&mut self) -> Result<()> {
        let columns: Columns = self.keys.iter().cloned().collect();
        let mut w = csv::Writer::from_writer(Vec::new());
        if !columns.is_empty() {
            w.write_record(&columns).map_err(|e| self.csv_err(e))?;
        }
        for row in &self.rows {
            w.write_record(Self::record(&columns, row))
                .map_err(|e| self.csv_err(e))?;
        }
        let bytes = w.into_inner().map_err(|e| AlgoError::Io {
            path: self.csv.clone(),
            source: e.into_error(),
        })?;
        write_atomic(&self.csv, &bytes)?;
        self.written = columns;
        Ok(())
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

    #[test]
    fn csv_quotes_odd_names_and_appends_rows() -> Result<()> {
        let dir = tempfile::tempdir().map_err(|source| AlgoError::Io {
            path: "tmp".into(),
            source,
        })?;
        let mut log = MetricsLogger::new(dir.path())?;
        let odd = "rewards/a,b \"c\"\nd".to_string();
        for it in 1..=3 {
            log.log(it, &BTreeMap::from([(odd.clone(), 1.0)]))?;
        }
        let text = std::fs::read_to_string(dir.path().join("metrics.csv")).expect("csv");
        let mut r = csv::Reader::from_reader(text.as_bytes());
        let header: Vec<String> = r
            .headers()
            .expect("header")
            .iter()
            .map(str::to_owned)
            .collect();
        assert_eq!(header, vec!["iteration".to_string(), odd]);
        let rows: Vec<csv::StringRecord> = r.records().map(|x| x.expect("row")).collect();
        assert_eq!(rows.len(), 3);
        assert_eq!(&rows[2][0], "3");
        Ok(())
    }

    #[test]
    fn resume_keeps_rows_up_to_the_checkpoint_and_drops_a_partial_line() -> Result<()> {
        let dir = tempfile::tempdir().map_err(|source| AlgoError::Io {
            path: "tmp".into(),
            source,
        })?;
        let mut log = MetricsLogger::new(dir.path())?;
        for it in 1..=4 {
            log.log(it, &BTreeMap::from([("a".to_string(), it as f64 * 0.5)]))?;
        }
        let jsonl = dir.path().join("metrics.jsonl");
        let mut text = std::fs::read_to_string(&jsonl).expect("jsonl");
        text.push_str(r#"{"a":9.0,"itera"#);
        std::fs::write(&jsonl, text).expect("write");
        let mut log = MetricsLogger::resume(dir.path(), 2)?;
        assert_eq!(log.rows().len(), 2);
        log.log(3, &BTreeMap::from([("a".to_string(), 7.0)]))?;
        let text = std::fs::read_to_string(&jsonl).expect("jsonl");
        assert_eq!(
            text,
            "{\"a\":0.5,\"iteration\":1.0}\n{\"a\":1.0,\"iteration\":2.0}\n{\"a\":7.0,\"iteration\":3.0}\n"
        );
        let csv = std::fs::read_to_string(dir.path().join("metrics.csv")).expect("csv");
        assert_eq!(csv, "a,iteration\n0.5,1\n1,2\n7,3\n");
        // A partial line in the middle ends the kept rows too.
        let log = MetricsLogger::resume(dir.path(), 0)?;
        assert!(log.rows().is_empty());
        assert_eq!(std::fs::read_to_string(&jsonl).expect("jsonl"), "");
        Ok(())
    }
}
