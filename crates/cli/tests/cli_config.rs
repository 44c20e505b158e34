//! End-to-end: `interplay config check|show` and `robot info` through the real binary.

mod common;

use std::path::Path;

fn interplay(args: &[&str], cwd: &Path) -> (i32, String, String) {
    common::interplay_in(args, Some(cwd))
}

fn write(dir: &Path, name: &str, text: &str) {
    std::fs::write(dir.join(name), text).expect("write");
}

#[test]
fn four_config_mistakes_give_four_distinct_errors() {
    let dir = tempfile::tempdir().expect("tmp");
    let d = dir.path();
    write(d, "unknown.yaml", "name: a\nrobot:\n  nmae: h1\n");
    write(d, "type.yaml", "name: a\nrun:\n  threads: many\n");
    write(d, "missing.yaml", "name: a\nextends: presets/nope.yaml\n");
    write(d, "c1.yaml", "extends: c2.yaml\nname: a\n");
    write(d, "c2.yaml", "extends: c1.yaml\n");
    let cases = [
        (
            "unknown.yaml",
            "unknown.yaml:3: robot.nmae: unknown field `nmae`",
        ),
        (
            "type.yaml",
            "type.yaml:3: run.threads: invalid type: string \"many\"",
        ),
        (
            "missing.yaml",
            "missing.yaml:2: extends: target `presets/nope.yaml` not found",
        ),
        ("c1.yaml", ".yaml:1: extends: cycle:"),
    ];
    for (file, expected) in cases {
        let (code, _, stderr) = interplay(&["config", "check", file], d);
        assert_eq!(code, 2, "{file}: {stderr}");
        assert!(
            stderr.contains(expected),
            "{file}: expected `{expected}` in:\n{stderr}"
        );
    }
}

#[test]
fn a_plugin_parameter_error_names_the_parameter_and_its_line() {
    // Reward-term builders and learner checks report the key within their section; the
    // error is placed at that key's own line, not at the section's.
    let dir = tempfile::tempdir().expect("tmp");
    let d = dir.path();
    let base = common::scripted();
    write(
        d,
        "reward.yaml",
        &format!(
            "extends: {base}\nname: a\nenv:\n  rewards:\n    contact:\n      f_min: 20.0\n      f_max: 5.0\n"
        ),
    );
    write(
        d,
        "learner.yaml",
        &format!(
            "extends: {base}\nname: a\nlearner:\n  constant_search:\n    steps: 3\n    sigma: -1.0\n"
        ),
    );
    for (file, expected) in [
        (
            "reward.yaml",
            "reward.yaml:7: env.rewards.contact.f_max: must be finite and >= f_min (20)",
        ),
        (
            "learner.yaml",
            "learner.yaml:6: learner.constant_search.sigma: must be > 0, got -1",
        ),
    ] {
        let (code, _, stderr) = interplay(&["config", "check", file], d);
        assert_eq!(code, 2, "{file}: {stderr}");
        assert!(
            stderr.contains(expected),
            "{file}: expected `{expected}` in:\n{stderr}"
        );
    }
}

#[test]
fn show_applies_overrides_and_check_accepts_the_base_file() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let (code, stdout, stderr) = interplay(
        &[
            "config",
            "show",
            "experiments/base.yaml",
            "--set",
            "run.threads=2",
        ],
        &root,
    );
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("threads: 2"), "{stdout}");
    assert!(stdout.contains("# hash: "), "{stdout}");
    let (code, stdout, stderr) = interplay(&["config", "check", "experiments/base.yaml"], &root);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.starts_with("ok: "), "{stdout}");
}

#[test]
fn bad_override_is_an_input_error() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let (code, _, stderr) = interplay(
        &[
            "config",
            "check",
            "experiments/base.yaml",
            "--set",
            "run.threads",
        ],
        &root,
    );
    assert_eq!(code, 2);
    assert!(
        stderr.contains("--set run.threads: expected KEY.PATH=VALUE"),
        "{stderr}"
    );
}

#[test]
fn robot_info_h1_lists_19_joints_and_the_mass() {
    let (code, stdout, stderr) = interplay(&["robot", "info", "h1"], Path::new("."));
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("19 joints"), "{stdout}");
    assert!(stdout.contains("total mass: 51.437 kg"), "{stdout}");
    let (code, stdout, _) = interplay(&["robot", "info", "h1", "--json"], Path::new("."));
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&stdout).expect("json");
    assert!(v.is_object());
}

#[test]
fn robot_info_unknown_target_is_an_input_error() {
    let (code, _, stderr) = interplay(&["robot", "info", "no_such_robot.urdf"], Path::new("."));
    assert_eq!(code, 2);
    assert!(stderr.contains("no_such_robot.urdf"), "{stderr}");
}

#[test]
fn train_writes_a_complete_run_directory() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let out = tempfile::tempdir().expect("tmp");
    let out_dir = format!("run.output_dir={}", out.path().display());
    let (code, stdout, stderr) = interplay(
        &[
            "train",
            "experiments/scripted.yaml",
            "--set",
            "run.iterations=1",
            "--set",
            "run.n_envs=1",
            "--set",
            "run.eval_episodes=1",
            "--set",
            &out_dir,
        ],
        &root,
    );
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("\"iterations\": 1"), "{stdout}");
    let dir = out.path().join("scripted/seed0");
    for file in [
        "config.resolved.yaml",
        "config.hash",
        "metrics.jsonl",
        "metrics.csv",
        "eval.json",
        "report.md",
        "curves.png",
    ] {
        assert!(dir.join(file).exists(), "missing {file}");
    }
    assert!(
        stdout.contains("| metric | before training | after training |"),
        "the report follows the summary: {stdout}"
    );
    let eval: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("eval.json")).expect("eval"))
            .expect("json");
    assert_eq!(eval["final"]["episodes"], 1);
    assert!(eval["final"]["success_rate"].is_number());
}

#[test]
fn grid_dry_run_lists_cells() {
    let dir = tempfile::tempdir().expect("tmp");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .expect("root");
    let base = root.join("experiments/quickstart.yaml");
    write(
        dir.path(),
        "g.yaml",
        &format!(
            "name: g\nexperiments: [{}]\nseeds: [0, 1]\naxes:\n  learner.ppo.n_epochs: [1, 2]\n",
            base.display()
        ),
    );
    let (code, stdout, stderr) = interplay(&["grid", "g.yaml", "--dry-run"], dir.path());
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("4 cells"), "{stdout}");
    assert!(stdout.contains("quickstart/n_epochs=2__seed1"), "{stdout}");
    assert_eq!(stdout.matches(" ok").count(), 4, "{stdout}");
}
