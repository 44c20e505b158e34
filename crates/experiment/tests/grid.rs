//! Grid expansion, the local scheduler, failure isolation and resume.

#![allow(clippy::unwrap_used)] // test helpers may panic

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use interplay_experiment::run::{RunState, read_status};
use interplay_experiment::{GridOptions, LoadedExperiment, Runner, load_grid, run_grid};
use serde_json::{Value, json};

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(&path, text).unwrap();
    path
}

fn setup(dir: &Path) -> PathBuf {
    write(
        dir,
        "presets/a.yaml",
        "name: alpha\nrun:\n  output_dir: ../runs\n",
    );
    write(dir, "presets/b.yaml", "extends: a.yaml\nname: beta\n");
    write(
        dir,
        "grids/g.yaml",
        "name: demo\nexperiments: [../presets/a.yaml, ../presets/b.yaml]\nseeds: [0, 1, 2]\naxes:\n  run.threads: [1, 2]\n",
    )
}

#[test]
fn cells_are_the_product_of_experiments_axes_and_seeds() {
    let dir = tempfile::tempdir().unwrap();
    let grid = load_grid(&setup(dir.path()), &[]).unwrap();
    assert_eq!(grid.cells.len(), 2 * 2 * 3);
    let ids: Vec<&str> = grid.cells.iter().map(|c| c.id.as_str()).collect();
    assert_eq!(ids[0], "alpha/threads=1__seed0");
    assert_eq!(ids[3], "alpha/threads=2__seed0");
    assert_eq!(ids[6], "beta/threads=1__seed0");
    assert_eq!(
        grid.cells[4].overrides,
        vec!["run.threads=2".to_string(), "run.seeds=[1]".to_string()]
    );
    for cell in &grid.cells {
        let loaded = grid.load_cell(cell).unwrap();
        assert_eq!(loaded.experiment.run.seeds, vec![cell.seed]);
    }
}

#[test]
fn seeds_default_to_each_experiments_own() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "a.yaml", "name: a\nrun:\n  seeds: [4, 5]\n");
    let g = write(dir.path(), "g.yaml", "name: g\nexperiments: [a.yaml]\n");
    let grid = load_grid(&g, &[]).unwrap();
    let seeds: Vec<u64> = grid.cells.iter().map(|c| c.seed).collect();
    assert_eq!(seeds, vec![4, 5]);
}

#[test]
fn duplicate_run_ids_and_empty_axes_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "a.yaml", "name: same\n");
    write(dir.path(), "b.yaml", "name: same\n");
    let g = write(
        dir.path(),
        "g.yaml",
        "name: g\nexperiments: [a.yaml, b.yaml]\n",
    );
    let text = load_grid(&g, &[]).unwrap_err().to_string();
    assert!(text.contains("same/seed0"), "{text}");
    let g = write(
        dir.path(),
        "h.yaml",
        "name: h\nexperiments: [a.yaml]\naxes:\n  run.threads: []\n",
    );
    let text = load_grid(&g, &[]).unwrap_err().to_string();
    assert!(text.contains("h.yaml:4: axes.run.threads"), "{text}");
}

/// Fails seed 1, panics on seed 2 of `beta`, succeeds otherwise; counts calls.
struct Flaky(AtomicUsize);

impl Runner for Flaky {
    fn run(
        &self,
        e: &LoadedExperiment,
        dir: &Path,
        threads: usize,
    ) -> Result<Value, interplay_experiment::run::RunnerError> {
        self.0.fetch_add(1, Ordering::SeqCst);
        assert!(dir.join("config.resolved.yaml").exists());
        let seed = e.experiment.run.seeds[0];
        match (e.experiment.name.as_str(), seed) {
            (_, 1) => Err("diverged".into()),
            ("beta", 2) => panic!("boom"),
            _ => Ok(json!({"seed": seed, "threads": threads})),
        }
    }
}

#[test]
fn failures_stay_in_their_cell_and_completed_cells_are_skipped_on_resume() {
    let dir = tempfile::tempdir().unwrap();
    let grid = load_grid(&setup(dir.path()), &[]).unwrap();
    let runner = Flaky(AtomicUsize::new(0));
    let options = GridOptions {
        workers: 2,
        threads: 4,
        force: false,
    };
    let outcomes = run_grid(&grid, &runner, &options);
    let count = |s: &str| outcomes.iter().filter(|o| o.status == s).count();
    assert_eq!(outcomes.len(), 12);
    assert_eq!(count("failed"), 4 + 2, "seed 1 everywhere, beta seed 2");
    assert_eq!(count("completed"), 6);
    let panicked = outcomes
        .iter()
        .find(|o| o.id == "beta/threads=1__seed2")
        .unwrap();
    assert!(panicked.detail.as_str().unwrap().contains("boom"));
    let ok = outcomes
        .iter()
        .find(|o| o.id == "alpha/threads=2__seed0")
        .unwrap();
    assert_eq!(
        ok.detail,
        json!({"seed": 0, "threads": 2}),
        "4 threads shared by 2 workers"
    );
    let status = read_status(ok.run_dir.as_ref().unwrap()).unwrap();
    assert!(matches!(status.state, RunState::Completed { .. }));
    assert!(dir.path().join("runs/demo.grid.json").exists());

    // Resume: only the failed cells run again.
    let again = run_grid(&grid, &runner, &options);
    assert_eq!(again.iter().filter(|o| o.status == "skipped").count(), 6);
    assert_eq!(runner.0.load(Ordering::SeqCst), 12 + 6);

    // A changed config is not the same run: it does not replace the cells' runs...
    let changed = load_grid(&grid.path, &["set=[\"description=changed\"]".into()]).unwrap();
    let third = run_grid(&changed, &runner, &options);
    assert!(third.iter().all(|o| o.status == "failed"), "{third:?}");
    assert!(
        third[0]
            .detail
            .as_str()
            .unwrap()
            .contains("config changed since the run started (description:"),
        "{:?}",
        third[0]
    );
    assert_eq!(runner.0.load(Ordering::SeqCst), 12 + 6, "no cell ran");
    // ...unless forced: then every cell reruns.
    let forced = GridOptions {
        force: true,
        ..options
    };
    let fourth = run_grid(&changed, &runner, &forced);
    assert_eq!(fourth.iter().filter(|o| o.status == "skipped").count(), 0);
    assert_eq!(runner.0.load(Ordering::SeqCst), 12 + 6 + 12);
}

#[test]
fn a_cell_whose_config_is_broken_fails_alone() {
    let dir = tempfile::tempdir().unwrap();
    write(
        dir.path(),
        "good.yaml",
        "name: good\nrun:\n  output_dir: runs\n",
    );
    write(dir.path(), "bad.yaml", "name: bad\nrobot:\n  name: t800\n");
    let g = write(
        dir.path(),
        "g.yaml",
        "name: g\nexperiments: [good.yaml, bad.yaml]\n",
    );
    let grid = load_grid(&g, &[]).unwrap();
    let runner = Flaky(AtomicUsize::new(0));
    let outcomes = run_grid(
        &grid,
        &runner,
        &GridOptions {
            workers: 1,
            threads: 1,
            force: false,
        },
    );
    assert_eq!(outcomes[0].status, "completed");
    assert_eq!(outcomes[1].status, "failed");
    assert!(
        outcomes[1]
            .detail
            .as_str()
            .unwrap()
            .contains("bad.yaml:3: robot.name"),
        "{:?}",
        outcomes[1]
    );
}

/// Records whether each call was a fresh run or a resume.
#[derive(Default)]
struct Recorder(std::sync::Mutex<Vec<&'static str>>);

impl Runner for Recorder {
    fn run(
        &self,
        _: &LoadedExperiment,
        _: &Path,
        _: usize,
    ) -> Result<Value, interplay_experiment::run::RunnerError> {
        self.0.lock().unwrap().push("run");
        Ok(json!({}))
    }
    fn resume(
        &self,
        _: &LoadedExperiment,
        _: &Path,
        _: usize,
    ) -> Result<Value, interplay_experiment::run::RunnerError> {
        self.0.lock().unwrap().push("resume");
        Ok(json!({}))
    }
}

#[test]
fn a_killed_or_failed_cell_of_the_same_config_resumes_unless_forced() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "a.yaml", "name: a\nrun:\n  output_dir: runs\n");
    let g = write(dir.path(), "g.yaml", "name: g\nexperiments: [a.yaml]\n");
    let grid = load_grid(&g, &[]).unwrap();
    let options = |force| GridOptions {
        workers: 1,
        threads: 1,
        force,
    };
    let status_file = dir.path().join("runs/a/seed0/status.json");
    let set_state = |state: &str| {
        let mut s: Value =
            serde_json::from_str(&std::fs::read_to_string(&status_file).unwrap()).unwrap();
        s["state"] = json!(state);
        s["error"] = json!("killed");
        std::fs::write(&status_file, s.to_string()).unwrap();
    };
    let r = Recorder::default();
    run_grid(&grid, &r, &options(false)); // fresh
    set_state("running"); // killed mid-run
    run_grid(&grid, &r, &options(false));
    set_state("failed");
    run_grid(&grid, &r, &options(false));
    set_state("running");
    run_grid(&grid, &r, &options(true)); // --force starts over
    set_state("running");
    let changed = load_grid(&g, &["set=[\"description=changed\"]".into()]).unwrap();
    let refused = run_grid(&changed, &r, &options(false)); // another config: not replaced
    assert_eq!(refused[0].status, "failed");
    run_grid(&changed, &r, &options(true)); // forced: a fresh run
    run_grid(&changed, &r, &options(false)); // completed: skipped, no call
    assert_eq!(
        *r.0.lock().unwrap(),
        vec!["run", "resume", "resume", "run", "run"]
    );
}

/// A grid of one experiment `a` (10 iterations, runs under `output_dir`), seed 0.
fn ten_iteration_grid(dir: &Path, output_dir: &str) -> PathBuf {
    write(
        dir,
        "a.yaml",
        &format!("name: a\nrun:\n  output_dir: {output_dir}\n  iterations: 10\n"),
    );
    write(dir, "g.yaml", "name: g\nexperiments: [a.yaml]\n")
}

/// One cell at a time on one thread, not forced.
fn serial() -> GridOptions {
    GridOptions {
        workers: 1,
        threads: 1,
        force: false,
    }
}

#[test]
fn raising_a_grids_iterations_continues_its_cells() {
    let dir = tempfile::tempdir().unwrap();
    let g = ten_iteration_grid(dir.path(), "runs");
    let options = serial();
    let cell_config = dir.path().join("runs/a/seed0/config.resolved.yaml");
    let r = Recorder::default();
    let first = run_grid(&load_grid(&g, &[]).unwrap(), &r, &options);
    assert_eq!(first[0].status, "completed");
    // A completed cell of 10 iterations, then the grid asks for 20: it continues that run
    // (and keeps the config it started with beside the new one).
    let more = load_grid(&g, &["set=[\"run.iterations=20\"]".into()]).unwrap();
    let again = run_grid(&more, &r, &options);
    assert_eq!(again[0].status, "completed", "{:?}", again[0].detail);
    let text = std::fs::read_to_string(&cell_config).unwrap();
    assert!(text.contains("iterations: 20"), "{text}");
    let kept = std::fs::read_dir(dir.path().join("runs/a/seed0"))
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            name.starts_with("config.") && name.ends_with(".yaml") && name != "config.resolved.yaml"
        })
        .count();
    assert_eq!(kept, 1, "the first config is kept");
    // Now completed at 20: skipped. Any other change is still refused.
    run_grid(&more, &r, &options);
    let other = load_grid(
        &g,
        &["set=[\"run.iterations=20\", \"description=changed\"]".into()],
    )
    .unwrap();
    assert_eq!(run_grid(&other, &r, &options)[0].status, "failed");
    // Fewer iterations than the run has are no continuation: refused, the run kept.
    let fewer = load_grid(&g, &["set=[\"run.iterations=15\"]".into()]).unwrap();
    let refused = run_grid(&fewer, &r, &options);
    assert_eq!(refused[0].status, "failed");
    assert!(
        refused[0]
            .detail
            .to_string()
            .contains("run.iterations: `20` -> `15`"),
        "{}",
        refused[0].detail
    );
    assert!(
        std::fs::read_to_string(&cell_config)
            .unwrap()
            .contains("iterations: 20")
    );
    assert_eq!(*r.0.lock().unwrap(), vec!["run", "resume"]);
}

#[test]
fn a_run_copied_under_another_output_dir_continues_there_with_more_iterations() {
    let dir = tempfile::tempdir().unwrap();
    let g = ten_iteration_grid(dir.path(), "small");
    let options = serial();
    let r = Recorder::default();
    run_grid(&load_grid(&g, &[]).unwrap(), &r, &options);
    // A larger scale in its own directory, seeded with a copy of the small run.
    let (from, to) = (dir.path().join("small/a"), dir.path().join("large/a"));
    std::fs::create_dir_all(to.join("seed0")).unwrap();
    for entry in std::fs::read_dir(from.join("seed0")).unwrap() {
        let entry = entry.unwrap();
        std::fs::copy(entry.path(), to.join("seed0").join(entry.file_name())).unwrap();
    }
    // (A path given as an override is relative to the working directory: give it whole.)
    let large = [format!(
        "set=[\"run.output_dir={}\", \"run.iterations=30\"]",
        dir.path().join("large").display()
    )];
    let outcome = run_grid(&load_grid(&g, &large).unwrap(), &r, &options);
    assert_eq!(outcome[0].status, "completed", "{:?}", outcome[0].detail);
    assert_eq!(*r.0.lock().unwrap(), vec!["run", "resume"]);
    // The small run itself is untouched.
    let small = std::fs::read_to_string(from.join("seed0/config.resolved.yaml")).unwrap();
    assert!(small.contains("iterations: 10"), "{small}");
}
