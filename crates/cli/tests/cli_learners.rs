//! Learners other than PPO through the same CLI: `learner.name` selects the example learner
//! for `train`, `train --resume`, `eval` and a grid axis; a learner a program registers trains
//! through `interplay_cli::run_from`; bad learner keys are input errors naming the key.

mod common;

use std::path::{Path, PathBuf};

use interplay_algos::checkpoint::{LearnerCheckpoint, learner_of};
use interplay_algos::error::AlgoError;
use interplay_algos::ppo::Metrics;
use interplay_algos::trainer::Algorithm;
use interplay_core::env::{StepOutput, VecMultiAgentEnv};
use interplay_experiment::learner::{
    ConstantSearch, Learner, LearnerKind, LoadedLearner, register_learner,
};

use common::{interplay, scripted};

/// `train` arguments: the scripted pair on a tiny budget with learner `name`.
fn tiny(out: &Path, name: &str, iterations: u64) -> Vec<String> {
    let mut a = vec!["train".to_owned(), scripted()];
    for s in [
        format!("run.output_dir={}", out.display()),
        format!("run.iterations={iterations}"),
        format!("learner.name={name}"),
        "run.n_envs=2".into(),
        "run.threads=1".into(),
        "run.checkpoint_every=1".into(),
        "run.eval_episodes=1".into(),
        "run.eval_video=false".into(),
        "env.episode_s=0.2".into(),
    ] {
        a.push("--set".into());
        a.push(s);
    }
    a
}

fn with_params(mut args: Vec<String>, params: &str) -> Vec<String> {
    args.push("--set".into());
    args.push(format!("learner.constant_search={params}"));
    args
}

fn run_ok(args: &[String]) {
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let (code, stdout, stderr) = interplay(&args);
    assert_eq!(code, 0, "{stdout}\n{stderr}");
}

fn search_at(run: &Path, iteration: u64) -> ConstantSearch {
    let exp = interplay_experiment::load(&run.join("config.resolved.yaml"), &[]).expect("exp");
    let env = interplay_experiment::train::build_env(&exp, 2, false).expect("env");
    let ckpt = run.join(format!("checkpoints/iter_{iteration:06}.safetensors"));
    ConstantSearch::load(&ckpt, env.spec())
        .expect("checkpoint")
        .0
}

#[test]
fn the_yaml_key_selects_the_example_learner_for_train_resume_and_eval() {
    let dir = tempfile::tempdir().expect("tmp");
    let params = "{sigma: 0.3, steps: 4}";
    run_ok(&with_params(
        tiny(&dir.path().join("a"), "constant_search", 4),
        params,
    ));
    let straight = dir.path().join("a/scripted/seed0");
    let ckpt = straight.join("checkpoints/iter_000004.safetensors");
    assert_eq!(learner_of(&ckpt).expect("reads"), "constant_search");
    let s = search_at(&straight, 4);
    assert_eq!((s.iteration, s.env_steps), (4, 4 * 4 * 2));
    assert_eq!(s.params.sigma, 0.3);
    assert!(straight.join("eval.json").is_file());

    // A killed run (its newest checkpoint cut short) resumes to the same search state.
    run_ok(&with_params(
        tiny(&dir.path().join("b"), "constant_search", 4),
        params,
    ));
    let run = dir.path().join("b/scripted/seed0");
    let newest = run.join("checkpoints/iter_000004.safetensors");
    let bytes = std::fs::read(&newest).expect("ckpt");
    std::fs::write(&newest, &bytes[..bytes.len() / 2]).expect("truncate");
    let run_s = run.display().to_string();
    let (code, stdout, stderr) = interplay(&["train", "--resume", &run_s]);
    assert_eq!(code, 0, "{stdout}\n{stderr}");
    assert_eq!(
        search_at(&run, 4),
        s,
        "resumed search differs from the uninterrupted run"
    );

    // Evaluation reads the checkpoint through the registry.
    let (code, stdout, stderr) = interplay(&["eval", &run_s, "--no-video", "--episodes", "1"]);
    assert_eq!(code, 0, "{stdout}\n{stderr}");
    assert!(stdout.contains("| all | 1 |"), "{stdout}");

    // Resuming under another learner is refused, naming both.
    let (code, _, stderr) = interplay(&[
        "train",
        "--resume",
        &run_s,
        "--set",
        "learner.name=ppo",
        "--set",
        "run.iterations=5",
    ]);
    assert_ne!(code, 0);
    assert!(
        stderr.contains("constant_search") && stderr.contains("`ppo`"),
        "{stderr}"
    );
}

#[test]
fn bad_learner_keys_are_input_errors_naming_the_key() {
    let qs = scripted();
    let (code, stdout, _) = interplay(&["learners"]);
    assert_eq!(code, 0);
    assert!(
        stdout.contains("ppo") && stdout.contains("constant_search"),
        "{stdout}"
    );
    for (set, expected) in [
        ("learner.name=sac", "unknown learner `sac`"),
        ("learner.constant_search={sigma: -1}", "sigma: must be > 0"),
        (
            "learner.constant_search={sigmaa: 1}",
            "unknown field `sigmaa`",
        ),
        (
            "learner.constant_serch={steps: 3}",
            "no such learner section",
        ),
        ("learner.ppo={steps: 3}", "unknown field `steps`"),
    ] {
        let (code, _, stderr) = interplay(&["config", "check", &qs, "--set", set]);
        assert_eq!(code, 2, "{set}: {stderr}");
        assert!(stderr.contains(expected), "{set}: {stderr}");
        let key = set.split('=').next().unwrap_or_default();
        assert!(stderr.contains(key), "names the key: {stderr}");
    }
}

#[test]
fn a_grid_axis_compares_ppo_with_the_example_learner() {
    let dir = tempfile::tempdir().expect("tmp");
    let grid = dir.path().join("g.yaml");
    let set: Vec<String> = tiny(&dir.path().join("runs"), "ppo", 2)
        .chunks(2)
        .skip(1)
        .filter(|kv| !kv[1].starts_with("learner."))
        .map(|kv| format!("    - \"{}\"", kv[1]))
        .collect();
    std::fs::write(
        &grid,
        format!(
            "name: g\nexperiments: [{}]\nseeds: [0]\naxes:\n  learner.name: [ppo, constant_search]\n\
             set:\n    - \"learner.ppo.n_steps=4\"\n    - \"learner.constant_search={{steps: 4}}\"\n{}\n",
            scripted(),
            set.join("\n")
        ),
    )
    .expect("write");
    let (code, stdout, stderr) = interplay(&["grid", &grid.display().to_string()]);
    assert_eq!(code, 0, "{stdout}\n{stderr}");
    for name in ["ppo", "constant_search"] {
        let run = dir.path().join(format!("runs/scripted/name={name}__seed0"));
        let ckpt = run.join("checkpoints/iter_000002.safetensors");
        assert_eq!(learner_of(&ckpt).expect(name), name);
        assert!(run.join("eval.json").is_file(), "{name}");
    }
}

/// A learner defined outside interplay: holds the default pose and counts iterations.
#[derive(Debug)]
struct HoldStill {
    iteration: u64,
    steps: u64,
    n_out: usize,
}

impl Algorithm for HoldStill {
    fn train_iteration(&mut self, env: &mut dyn VecMultiAgentEnv) -> Result<Metrics, AlgoError> {
        let spec = env.spec().clone();
        let mut out = StepOutput::new(&spec);
        env.reset(self.iteration, &mut out)?;
        env.step(&vec![0.0; self.n_out * spec.n_envs], &mut out)?;
        self.iteration += 1;
        self.steps += spec.n_envs as u64;
        let reward = out.rewards.iter().map(|r| f64::from(*r)).sum::<f64>();
        Ok(Metrics::from([("hold/reward".to_owned(), reward)]))
    }
    fn iteration(&self) -> u64 {
        self.iteration
    }
    fn save_checkpoint(&self, path: &Path, env_schedule: &[f64]) -> Result<(), AlgoError> {
        LearnerCheckpoint {
            learner: "hold_still".into(),
            iteration: self.iteration,
            env_schedule: env_schedule.to_vec(),
            ..LearnerCheckpoint::default()
        }
        .save(path)
    }
    fn restart_episodes(&mut self, _env: &mut dyn VecMultiAgentEnv) -> Result<(), AlgoError> {
        Ok(())
    }
}

impl Learner for HoldStill {
    fn act_deterministic(&self, policy_obs: &[f32]) -> Result<Vec<f32>, AlgoError> {
        // One env acts at evaluation: as many zeros as one env's actions.
        let _ = policy_obs;
        Ok(vec![0.0; self.n_out])
    }
    fn env_steps(&self) -> u64 {
        self.steps
    }
}

fn hold_still() -> LearnerKind {
    LearnerKind {
        name: "hold_still",
        about: "test: zero actions",
        check: |_| Ok(()),
        create: |init| {
            Ok(Box::new(HoldStill {
                iteration: 0,
                steps: 0,
                n_out: init.spec.n_agents() * init.spec.act_dim(),
            }))
        },
        load: |path, spec| {
            let ck = LearnerCheckpoint::load(path)?;
            Ok(LoadedLearner {
                learner: Box::new(HoldStill {
                    iteration: ck.iteration,
                    steps: 0,
                    n_out: spec.n_agents() * spec.act_dim(),
                }),
                env_schedule: ck.env_schedule,
            })
        },
    }
}

#[test]
fn a_learner_registered_by_a_program_trains_through_the_cli_library() {
    register_learner(hold_still());
    let dir = tempfile::tempdir().expect("tmp");
    let mut args = vec!["interplay".to_owned()];
    args.extend(tiny(dir.path(), "hold_still", 3));
    assert_eq!(interplay_cli::run_from(&args), 0);
    let run: PathBuf = dir.path().join("scripted/seed0");
    let ckpt = run.join("checkpoints/iter_000003.safetensors");
    assert_eq!(learner_of(&ckpt).expect("reads"), "hold_still");
    let rows = std::fs::read_to_string(run.join("metrics.jsonl")).expect("metrics");
    assert_eq!(rows.lines().count(), 3);
    assert!(rows.contains("hold/reward"), "{rows}");
    let eval: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("eval.json")).expect("eval"))
            .expect("json");
    assert_eq!(eval["final"]["episodes"], 1);
}

#[test]
fn a_killed_grid_cell_continues_from_its_checkpoint() {
    let dir = tempfile::tempdir().expect("tmp");
    let grid = dir.path().join("g.yaml");
    let set: Vec<String> = with_params(
        tiny(&dir.path().join("runs"), "constant_search", 4),
        "{sigma: 0.3, steps: 4}",
    )
    .chunks(2)
    .skip(1)
    .map(|kv| format!("    - \"{}\"", kv[1]))
    .collect();
    std::fs::write(
        &grid,
        format!(
            "name: g\nexperiments: [{}]\nseeds: [0]\nset:\n{}\n",
            scripted(),
            set.join("\n")
        ),
    )
    .expect("write");
    let grid_s = grid.display().to_string();
    let (code, stdout, stderr) = interplay(&["grid", &grid_s]);
    assert_eq!(code, 0, "{stdout}\n{stderr}");
    let run = dir.path().join("runs/scripted/seed0");
    let finished = search_at(&run, 4);

    // Killed after iteration 2: status still `running`, the later checkpoints gone.
    for it in [3, 4] {
        std::fs::remove_file(run.join(format!("checkpoints/iter_{it:06}.safetensors")))
            .expect("rm");
    }
    let status = run.join("status.json");
    let mut s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&status).expect("status")).expect("json");
    s["state"] = "running".into();
    std::fs::write(&status, s.to_string()).expect("write");
    let first = run.join("checkpoints/iter_000001.safetensors");
    let written = std::fs::metadata(&first)
        .and_then(|m| m.modified())
        .expect("mtime");
    let (code, stdout, stderr) = interplay(&["grid", &grid_s]);
    assert_eq!(code, 0, "{stdout}\n{stderr}");
    // A restart from scratch would give the same final state, but rewrite iteration 1.
    let now = std::fs::metadata(&first)
        .and_then(|m| m.modified())
        .expect("mtime");
    assert_eq!(now, written, "the cell started over instead of continuing");
    assert_eq!(search_at(&run, 4), finished, "the continued cell differs");
    let rows = std::fs::read_to_string(run.join("metrics.jsonl")).expect("metrics");
    assert_eq!(
        rows.lines().count(),
        4,
        "iterations 3 and 4 logged once: {rows}"
    );
}
