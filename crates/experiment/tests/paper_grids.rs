//! The paper's grids (Tables 1–3) at a tiny budget: retarget → train → evaluate → report.

#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may panic

use std::path::{Path, PathBuf};

use interplay_experiment::train::TrainRunner;
use interplay_experiment::{GridOptions, load_grid, run_grid};
use interplay_report::write_report;

fn grid_file(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../experiments/grids/{name}.yaml"))
}

/// Overrides that shrink every cell to one iteration of a few steps on one short clip.
fn tiny(out: &Path) -> Vec<String> {
    let set = [
        format!("run.output_dir={}", out.display()),
        format!("retarget.cache_dir={}", out.join("cache").display()),
        "run.iterations=1".into(),
        "run.n_envs=1".into(),
        "run.eval_episodes=1".into(),
        "run.eval_video=false".into(),
        "run.threads=1".into(),
        "algo.n_steps=4".into(),
        "algo.n_epochs=1".into(),
        "algo.n_minibatches=1".into(),
        "algo.network.actor_hidden=[16]".into(),
        "algo.network.critic_hidden=[16]".into(),
        "env.episode_s=0.2".into(),
        "data.clips=[handshake_00]".into(),
        "data.max_frames=12".into(),
        "retarget.params.shape_fit.iterations=40".into(),
        "retarget.params.motion_fit.iterations=10".into(),
        "retarget.params.harmanoid.shape_fit.iterations=40".into(),
        "retarget.params.harmanoid.root_offset.iterations=10".into(),
        "retarget.params.harmanoid.refine.iterations=5".into(),
    ];
    let list = serde_json::to_string(&set).unwrap();
    vec!["seeds=[0]".into(), format!("set={list}")]
}

fn run_tiny(name: &str, rows: usize) {
    let out = tempfile::tempdir().unwrap();
    let grid = load_grid(&grid_file(name), &tiny(out.path())).unwrap();
    assert_eq!(grid.cells.len(), rows);
    let options = GridOptions {
        workers: 1,
        threads: 1,
        force: false,
    };
    let outcomes = run_grid(&grid, &TrainRunner, &options);
    for o in &outcomes {
        assert_eq!(o.status, "completed", "{}: {}", o.id, o.detail);
        assert!(o.detail["eval"]["success_rate"].is_number(), "{}", o.detail);
    }
    let summary = out.path().join(format!("{name}.grid.json"));
    let table = write_report(&summary, &grid.spec.report).unwrap();
    assert_eq!(table.rows.len(), rows);
    assert!(table.rows.iter().all(|r| r.cells[0].is_some()), "{table:?}");
    let md = std::fs::read_to_string(out.path().join(format!("{name}.report.md"))).unwrap();
    assert!(md.contains(&grid.spec.report.title), "{md}");
}

#[test]
fn table1_runs_to_a_report() {
    run_tiny("table1", 3);
}

#[test]
fn table2_runs_to_a_report() {
    run_tiny("table2", 3);
}

#[test]
fn table3_runs_to_a_report() {
    run_tiny("table3", 4);
}
