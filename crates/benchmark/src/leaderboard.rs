//! The leaderboard: one entry per (task, method) with the protocol's metrics per seed, the
//! training budget and the hardware; rendered as Markdown with mean ± 95 % CI and the IQM with
//! its bootstrap interval (rliable). The JSON file is the source of truth; the Markdown is
//! generated from it.

use std::collections::BTreeMap;
use std::path::Path;

use interplay_report::stats::{iqm_bootstrap_ci, mean_ci95};
use serde::{Deserialize, Serialize};

use crate::error::{BenchmarkError, Result};
use crate::protocol::ProtocolResult;

/// The metrics a leaderboard keeps per seed (the protocol's overall summary).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeedMetrics {
    /// Training seed (or policy seed for untrained baselines).
    pub seed: u64,
    /// Pair success rate.
    pub success_rate: f64,
    /// E_g-MPJPE (mm).
    pub g_mpjpe_mm: f64,
    /// E_MPJPE (mm).
    pub mpjpe_mm: f64,
    /// Contact F1 (absent when no test episode defines one).
    pub contact_f1: Option<f64>,
}

impl SeedMetrics {
    /// The row values of one protocol result.
    pub fn from_result(seed: u64, r: &ProtocolResult) -> Self {
        let s = &r.report.all;
        Self {
            seed,
            success_rate: s.success_rate,
            g_mpjpe_mm: s.g_mpjpe_mm,
            mpjpe_mm: s.mpjpe_mm,
            contact_f1: s.contact_f1,
        }
    }
}

/// One method on one task.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Entry {
    /// Task id, e.g. `Hug-H1-v0`.
    pub task: String,
    /// The task definition hash the results were measured on.
    pub definition_hash: String,
    /// Method name.
    pub method: String,
    /// Metrics per seed.
    pub seeds: Vec<SeedMetrics>,
    /// Training budget in env steps per seed (0 for untrained baselines).
    pub budget_env_steps: u64,
    /// Where it ran (CPU model and cores, GPU if any).
    pub hardware: String,
    /// Date of the run, `YYYY-MM-DD`.
    pub date: String,
    /// Free text: the config, a link to code, remarks.
    #[serde(default)]
    pub notes: String,
}

/// Every entry, sorted by task then method.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Leaderboard {
    /// Entries.
    pub entries: Vec<Entry>,
}

impl Leaderboard {
    /// Reads a leaderboard file; a missing file is an empty leaderboard.
    pub fn load(path: &Path) -> Result<Self> {
        let text = match std::fs::read_to_string(path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Self::default()),
            Err(e) => return Err(file_err(path, e)),
        };
        serde_json::from_str(&text).map_err(|e| BenchmarkError::File {
            path: path.to_owned(),
            message: format!("line {}, column {}: {e}", e.line(), e.column()),
        })
    }

    /// Writes the leaderboard atomically (JSON), and its Markdown beside it when `markdown`.
    pub fn save(&self, path: &Path, markdown: Option<&Path>) -> Result<()> {
        let text = serde_json::to_string_pretty(self).map_err(|e| file_err(path, e))?;
        interplay_core::io::write_atomic(path, text + "\n").map_err(|e| file_err(path, e))?;
        if let Some(md) = markdown {
            interplay_core::io::write_atomic(md, self.to_markdown())
                .map_err(|e| file_err(md, e))?;
        }
        Ok(())
    }

    /// Adds `entry`, replacing an entry of the same task and method.
    pub fn upsert(&mut self, entry: Entry) {
        self.entries
            .retain(|e| !(e.task == entry.task && e.method == entry.method));
        self.entries.push(entry);
        self.entries
            .sort_by(|a, b| (&a.task, &a.method).cmp(&(&b.task, &b.method)));
    }

    /// The entry of `method` on `task`.
    pub fn get(&self, task: &str, method: &str) -> Option<&Entry> {
        self.entries
            .iter()
            .find(|e| e.task == task && e.method == method)
    }

    /// One Markdown table per task.
    pub fn to_markdown(&self) -> String {
        let mut by_task: BTreeMap<&str, Vec<&Entry>> = BTreeMap::new();
        for e in &self.entries {
            by_task.entry(&e.task).or_default().push(e);
        }
        let mut out = String::from(
            "# interplay leaderboard\n\nGenerated from `leaderboard.json` by \
             `interplay benchmark baselines` and `interplay benchmark add` (see \
             docs/benchmark.md); do not edit by hand. Success and errors are \
             mean ± 95 % CI (Student t) over seeds; IQM success with its 95 % percentile \
             bootstrap interval.\n",
        );
        for (task, entries) in by_task {
            out.push_str(&format!("\n## {task}\n\n"));
            out.push_str(
                "| method | seeds | success | IQM success | E_g-MPJPE (mm) | E_MPJPE (mm) | contact F1 | budget (env steps) | hardware | date | definition |\n\
                 |---|---|---|---|---|---|---|---|---|---|---|\n",
            );
            for e in entries {
                out.push_str(&row(e));
            }
        }
        out
    }
}

fn row(e: &Entry) -> String {
    let col = |f: &dyn Fn(&SeedMetrics) -> Option<f64>, digits: usize| {
        let xs: Vec<f64> = e.seeds.iter().filter_map(f).collect();
        fmt_mean_ci(&xs, digits)
    };
    let success: Vec<f64> = e.seeds.iter().map(|s| s.success_rate).collect();
    let iqm = iqm_bootstrap_ci(&success, 2000, 0).map_or("—".into(), |(m, lo, hi)| {
        format!("{m:.3} [{lo:.3}, {hi:.3}]")
    });
    format!(
        "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | `{}` |\n",
        e.method,
        e.seeds.len(),
        col(&|s| Some(s.success_rate), 3),
        iqm,
        col(&|s| Some(s.g_mpjpe_mm), 1),
        col(&|s| Some(s.mpjpe_mm), 1),
        col(&|s| s.contact_f1, 3),
        e.budget_env_steps,
        e.hardware,
        e.date,
        short_hash(&e.definition_hash),
    )
}

/// `mean ± half-width`, or just the mean for one seed, or `—` for none.
pub fn fmt_mean_ci(xs: &[f64], digits: usize) -> String {
    match mean_ci95(xs) {
        None => "—".into(),
        Some(m) => match m.half_width {
            Some(h) => format!("{:.*} ± {:.*}", digits, m.mean, digits, h),
            None => format!("{:.*}", digits, m.mean),
        },
    }
}

fn short_hash(h: &str) -> &str {
    h.get(..12).unwrap_or(h)
}

fn file_err(path: &Path, e: impl std::fmt::Display) -> BenchmarkError {
    BenchmarkError::File {
        path: path.to_owned(),
        message: e.to_string(),
    }
}
