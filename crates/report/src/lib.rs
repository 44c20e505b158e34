//! interplay-report: what a finished run or grid is turned into for people to read.
//!
//! - [`write_report`] / [`write_plots`]: a grid summary as Markdown and CSV tables (mean ±
//!   95 % CI over seeds, IQM with bootstrap intervals) and PNG charts;
//! - [`write_run_report`]: one run's `report.md`, `curves.png` and `diagnostics.png`;
//! - [`stats`]: Student-t intervals, IQM and its bootstrap interval;
//! - [`plot`]: a small line and bar chart rasterizer with a built-in bitmap font.
//!
//! It reads only files (`summary.json`, `eval.json`, `metrics.jsonl`), so it depends on no
//! training crate.

pub mod plot;
mod reports;
pub mod stats;

pub use reports::{
    Aggregate, Plots, ReportSpec, Row, RunReport, Table, build_table, mean_curve, read_curve,
    read_series, write_plots, write_report, write_run_report,
};
