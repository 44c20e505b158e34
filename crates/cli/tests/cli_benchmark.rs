//! End-to-end: `interplay benchmark ...` and training a task file through the real binary.

mod common;

use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn interplay(args: &[&str], cwd: &Path) -> (i32, String, String) {
    common::interplay_in(args, Some(cwd))
}

/// Scripted references and tiny budgets: the mechanics, not the numbers.
const FAST: [&str; 4] = [
    "--set",
    "data.source=scripted",
    "--set",
    "env.episode_s=0.3",
];

#[test]
fn list_show_and_unknown_tasks() {
    let dir = tempfile::tempdir().expect("tmp");
    let (code, out, _) = interplay(&["benchmark", "list"], dir.path());
    assert_eq!(code, 0);
    assert!(
        out.contains("InteractionTrack-H1-v0") && out.contains("Dance-H1-v0"),
        "{out}"
    );
    let (code, out, err) = interplay(&["benchmark", "show", "Hug-H1-v0"], dir.path());
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("json");
    assert_eq!(v["test_clips"], serde_json::json!(["hug_05", "hug_06"]));
    assert_eq!(v["definition"]["id"], "Hug-H1-v0");
    let (code, _, err) = interplay(
        &["benchmark", "eval", "Hug-H1-v7", "--policy", "zero"],
        dir.path(),
    );
    assert_eq!(code, 2);
    assert!(err.contains("unknown task `Hug-H1-v7`"), "{err}");
}

#[test]
fn a_trained_task_run_is_evaluated_by_the_protocol_and_added_to_a_leaderboard() {
    let dir = tempfile::tempdir().expect("tmp");
    let d = dir.path();
    let task = repo().join("experiments/tasks/Dance-H1-v0.yaml");
    let out_dir = d.join("runs");
    let mut args = vec!["train", task.to_str().expect("utf8")];
    args.extend(FAST);
    let tiny = [
        "run.iterations=1".to_owned(),
        "run.n_envs=2".to_owned(),
        "run.eval_episodes=1".to_owned(),
        "run.eval_video=false".to_owned(),
        "learner.ppo.n_steps=8".to_owned(),
        "learner.ppo.n_minibatches=1".to_owned(),
        "learner.ppo.n_epochs=1".to_owned(),
        format!("run.output_dir={}", out_dir.display()),
    ];
    for s in &tiny {
        args.extend(["--set", s.as_str()]);
    }
    let (code, out, err) = interplay(&args, d);
    assert_eq!(code, 0, "{out}\n{err}");
    let run = out_dir.join("Dance-H1-v0/seed0");
    let result: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(run.join("benchmark.json")).expect("benchmark.json"),
    )
    .expect("json");
    assert_eq!(result["task"], "Dance-H1-v0");
    assert_eq!(result["report"]["all"]["episodes"], 4);

    // The same run evaluated again with 1 scene (trained with 2) gives the same metrics.
    let mut eval = vec![
        "benchmark",
        "eval",
        "Dance-H1-v0",
        "--policy",
        run.to_str().expect("utf8"),
    ];
    eval.extend(FAST);
    let out_json = d.join("seed0.json");
    eval.extend(["--out", out_json.to_str().expect("utf8")]);
    let (code, _, err) = interplay(&eval, d);
    assert_eq!(code, 0, "{err}");
    let again: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out_json).expect("out")).expect("json");
    assert_eq!(again["report"], result["report"]);

    let board = d.join("lb.json");
    let (code, out, err) = interplay(
        &[
            "benchmark",
            "add",
            out_json.to_str().expect("utf8"),
            "--method",
            "ippo-tiny",
            "--budget",
            "16",
            "--leaderboard",
            board.to_str().expect("utf8"),
        ],
        d,
    );
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("Dance-H1-v0 ippo-tiny"), "{out}");
    let md = std::fs::read_to_string(d.join("lb.md")).expect("markdown");
    assert!(md.contains("| ippo-tiny | 1 |"), "{md}");
}
