//! End-to-end through the real binary, on tiny budgets: `train` (periodic eval, videos,
//! checkpoints), `train --resume` after a simulated crash, `eval`, `render` (run, clip,
//! robot) and `report` (table + plots).

mod common;

use std::path::{Path, PathBuf};

use candle_core::Device;
use interplay_algos::ppo::Ppo;
use interplay_core::env::VecMultiAgentEnv;

use common::{interplay, scripted_train_args};

/// `train` arguments for a run of 2 iterations × 4 steps, 1 env, 0.2 s episodes.
fn tiny(out: &Path, extra: &[&str]) -> Vec<String> {
    let sets = [
        format!("run.output_dir={}", out.display()),
        "run.iterations=2".into(),
        "run.n_envs=1".into(),
        "run.threads=1".into(),
        "run.checkpoint_every=1".into(),
        "run.eval_every=1".into(),
        "run.eval_episodes=1".into(),
        "learner.ppo.n_steps=4".into(),
        "learner.ppo.n_minibatches=1".into(),
        "env.episode_s=0.2".into(),
    ];
    scripted_train_args(&sets, extra)
}

fn run_tiny(out: &Path, extra: &[&str]) -> PathBuf {
    let args = tiny(out, extra);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let (code, stdout, stderr) = interplay(&args);
    assert_eq!(code, 0, "{stdout}\n{stderr}");
    out.join("scripted/seed0")
}

fn iterations(run: &Path) -> Vec<u64> {
    std::fs::read_to_string(run.join("metrics.jsonl"))
        .expect("metrics")
        .lines()
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).expect("row");
            v["iteration"].as_f64().expect("iteration") as u64
        })
        .collect()
}

fn params(run: &Path, ckpt: &str) -> Vec<Vec<f32>> {
    let exp = interplay_experiment::load(&run.join("config.resolved.yaml"), &[]).expect("exp");
    let env = interplay_experiment::train::build_env(&exp, 1, false).expect("env");
    let ppo = Ppo::load(
        &run.join("checkpoints").join(ckpt),
        env.spec(),
        &Device::Cpu,
    )
    .expect("checkpoint");
    ppo.actor_critic()
        .vars()
        .iter()
        .map(|v| v.flatten_all().and_then(|t| t.to_vec1()).expect("vec"))
        .collect()
}

#[test]
fn train_logs_periodic_evals_and_resumes_after_a_crash_bit_for_bit() {
    let dir = tempfile::tempdir().expect("tmp");
    let straight = run_tiny(&dir.path().join("a"), &[]);
    let row1: serde_json::Value = serde_json::from_str(
        std::fs::read_to_string(straight.join("metrics.jsonl"))
            .expect("metrics")
            .lines()
            .next()
            .expect("row"),
    )
    .expect("json");
    assert!(row1.get("eval/success_rate").is_some(), "{row1}");
    assert!(straight.join("videos/reach_hands.gif").is_file());
    assert!(
        straight
            .join("videos/iter_000001/reach_hands.gif")
            .is_file()
    );
    let eval: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(straight.join("eval.json")).expect("eval"))
            .expect("json");
    assert!(
        eval["per_category"]
            .as_object()
            .is_some_and(|m| !m.is_empty())
    );
    assert_eq!(eval["videos"][0], "videos/reach_hands.gif");

    // A second run, then the crash: the newest checkpoint cut short, a partial metrics line.
    let run = run_tiny(&dir.path().join("b"), &[]);
    let newest = run.join("checkpoints/iter_000002.safetensors");
    let bytes = std::fs::read(&newest).expect("ckpt");
    std::fs::write(&newest, &bytes[..bytes.len() / 2]).expect("truncate");
    let mut jsonl = std::fs::read_to_string(run.join("metrics.jsonl")).expect("metrics");
    jsonl.push_str("{\"charts/SPS\":12");
    std::fs::write(run.join("metrics.jsonl"), jsonl).expect("write");
    let run_s = run.display().to_string();
    let (code, stdout, stderr) = interplay(&["train", "--resume", &run_s]);
    assert_eq!(code, 0, "{stdout}\n{stderr}");
    assert!(
        stderr.contains("iter_000002"),
        "the skipped checkpoint is named: {stderr}"
    );
    assert_eq!(iterations(&run), vec![1, 2], "rows unique after resume");
    assert_eq!(
        params(&straight, "iter_000002.safetensors"),
        params(&run, "iter_000002.safetensors"),
        "resumed parameters differ from the uninterrupted run"
    );
}

#[test]
fn eval_render_and_bad_output_dirs() {
    let dir = tempfile::tempdir().expect("tmp");
    // Trained with 2 envs: evaluation (1 env) must not need the rollout state's shape.
    let run = run_tiny(
        &dir.path().join("r"),
        &["--set", "run.eval_video=false", "--set", "run.n_envs=2"],
    );
    assert!(
        !run.join("videos").exists(),
        "run.eval_video=false writes no videos"
    );
    let run_s = run.display().to_string();
    let out = dir.path().join("ev");
    let out_s = out.display().to_string();
    let (code, stdout, stderr) = interplay(&[
        "eval",
        &run_s,
        "--clips",
        "reach_hands",
        "--episodes",
        "2",
        "--out",
        &out_s,
    ]);
    assert_eq!(code, 0, "{stdout}\n{stderr}");
    assert!(stdout.contains("| all | 2 |"), "{stdout}");
    assert!(out.join("videos/reach_hands.gif").is_file());
    let ev: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("eval.json")).expect("eval"))
            .expect("json");
    assert_eq!(ev["final"]["episodes"], 2);
    // A checkpoint file works too; an unknown clip is an input error naming it.
    let ck = run
        .join("checkpoints/iter_000001.safetensors")
        .display()
        .to_string();
    let (code, stdout, stderr) = interplay(&["eval", &ck, "--no-video", "--out", &out_s]);
    assert_eq!(code, 0, "{stdout}\n{stderr}");
    assert!(stdout.contains("iter_000001"), "{stdout}");
    let (code, _, stderr) = interplay(&["eval", &run_s, "--clips", "nope"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("nope"), "{stderr}");

    let gif = dir.path().join("run.gif");
    let gif_s = gif.display().to_string();
    let (code, stdout, stderr) = interplay(&[
        "render", &run_s, "--out", &gif_s, "--width", "96", "--height", "72",
    ]);
    assert_eq!(code, 0, "{stdout}\n{stderr}");
    assert_eq!(gif_size(&gif), (96, 72));
    let clip = dir.path().join("clip.gif");
    let clip_s = clip.display().to_string();
    let (code, stdout, stderr) = interplay(&[
        "render",
        "reach_hands",
        "--out",
        &clip_s,
        "--width",
        "64",
        "--height",
        "48",
    ]);
    assert_eq!(code, 0, "{stdout}\n{stderr}");
    assert!(
        stdout.contains("reference motion of `reach_hands`"),
        "{stdout}"
    );
    assert_eq!(gif_size(&clip), (64, 48));
    let png = dir.path().join("h1.png").display().to_string();
    let (code, stdout, _) = interplay(&[
        "render", "h1", "--out", &png, "--width", "64", "--height", "48",
    ]);
    assert!(code == 0 && stdout.contains("PNG"), "{stdout}");

    // An output directory that cannot be created: a clear error naming the path.
    let blocker = dir.path().join("blocker");
    std::fs::write(&blocker, "a file").expect("write");
    let bad = tiny(&blocker.join("sub"), &[]);
    let bad: Vec<&str> = bad.iter().map(String::as_str).collect();
    let (code, _, stderr) = interplay(&bad);
    assert_ne!(code, 0);
    assert!(stderr.contains("blocker"), "{stderr}");
}

fn gif_size(path: &Path) -> (u16, u16) {
    let file = std::fs::File::open(path).expect("gif");
    let decoder = gif::DecodeOptions::new()
        .read_info(file)
        .expect("gif header");
    (decoder.width(), decoder.height())
}

#[test]
fn report_writes_tables_and_png_plots_from_a_grid_folder() {
    let dir = tempfile::tempdir().expect("tmp");
    let root = dir.path();
    let mut cells = Vec::new();
    for (exp, base) in [("ppo", 1.0), ("mappo", 2.0)] {
        for seed in 0..2 {
            let run = root.join(exp).join(format!("seed{seed}"));
            std::fs::create_dir_all(&run).expect("dir");
            let rows: Vec<String> = (1..=3)
                .map(|it| {
                    format!(
                        "{{\"iteration\":{it}.0,\"charts/global_step\":{}.0,\"charts/episodic_return\":{}}}",
                        it * 100,
                        base * f64::from(it) + f64::from(seed)
                    )
                })
                .collect();
            std::fs::write(run.join("metrics.jsonl"), rows.join("\n") + "\n").expect("write");
            let succ = 0.25 * base + 0.1 * f64::from(seed);
            let eval = serde_json::json!({"per_category": {"handshake": {"success_rate": succ}, "hug": {"success_rate": succ / 2.0}}});
            std::fs::write(run.join("eval.json"), eval.to_string()).expect("write");
            if exp == "ppo" {
                // Held-out clips for one row only: the test plot has that row alone.
                let test = serde_json::json!({"per_category": {"push": {"success_rate": 0.5}}});
                std::fs::write(run.join("test_eval.json"), test.to_string()).expect("write");
            }
            cells.push(serde_json::json!({
                "id": format!("{exp}/seed{seed}"), "run_dir": run.display().to_string(),
                "status": "completed", "detail": {"eval": {"success_rate": succ}}, "seconds": 1.0
            }));
        }
    }
    let summary = serde_json::json!({"grid": "g", "file": "missing.yaml", "cells": cells});
    std::fs::write(root.join("g.grid.json"), summary.to_string()).expect("write");
    let root_s = root.display().to_string();
    let (code, stdout, stderr) = interplay(&["report", &root_s]);
    assert_eq!(code, 0, "{stdout}\n{stderr}");
    assert!(
        stdout.contains("ppo") && stdout.contains("mappo"),
        "{stdout}"
    );
    for name in [
        "g.report.md",
        "g.report.csv",
        "g.curves.png",
        "g.success.png",
    ] {
        assert!(root.join(name).is_file(), "{name} missing");
    }
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(root.join("g.curves.png")).expect("png"),
    ));
    let reader = decoder.read_info().expect("png header");
    assert_eq!((reader.info().width, reader.info().height), (720, 420));
    assert!(stdout.contains("g.test_success.png"), "{stdout}");
    assert!(root.join("g.test_success.png").is_file());
    let (code, _, stderr) = interplay(&["report", &root.join("nothing").display().to_string()]);
    assert_eq!(code, 2, "{stderr}");

    // The grid YAML alone finds the summary where `interplay grid` writes it.
    let scripted = common::scripted();
    let grid = root.join("g.yaml");
    let text = format!(
        "name: g\nexperiments: [{}]\nset: [run.output_dir={root_s}]\nreport:\n  rows: {{ppo: PPO}}\n",
        scripted
    );
    std::fs::write(&grid, text).expect("write");
    let (code, stdout, stderr) = interplay(&["report", &grid.display().to_string()]);
    assert_eq!(code, 0, "{stdout}\n{stderr}");
    assert!(
        stdout.contains("| PPO |"),
        "the grid's row labels: {stdout}"
    );
    std::fs::remove_file(root.join("g.grid.json")).expect("rm");
    let (code, _, stderr) = interplay(&["report", &grid.display().to_string()]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("run `interplay grid"), "{stderr}");
}

#[test]
fn a_finished_run_continued_to_more_iterations_equals_the_longer_run_bit_for_bit() {
    let dir = tempfile::tempdir().expect("tmp");
    let more = ["--set", "run.iterations=4"];
    let straight = run_tiny(&dir.path().join("a"), &more);
    // Finished at 2 iterations (final evaluation and all), then continued to 4.
    let run = run_tiny(&dir.path().join("b"), &[]);
    run_tiny(&dir.path().join("b"), &[&more[..], &["--resume"]].concat());
    assert_eq!(iterations(&run), vec![1, 2, 3, 4]);
    assert_eq!(
        params(&straight, "iter_000004.safetensors"),
        params(&run, "iter_000004.safetensors"),
        "the continued run differs from the one trained to 4 iterations at once"
    );
    // Fewer iterations than the run has are not a continuation.
    let args = tiny(
        &dir.path().join("b"),
        &["--set", "run.iterations=3", "--resume"],
    );
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let (code, _, stderr) = interplay(&args);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("run.iterations: `4` -> `3`"), "{stderr}");
    assert_eq!(iterations(&run), vec![1, 2, 3, 4], "the run is untouched");
}
