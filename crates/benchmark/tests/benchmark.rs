//! Task registry, splits, frozen definitions, the protocol and the leaderboard.

use std::collections::BTreeSet;

use interplay_benchmark::leaderboard::fmt_mean_ci;
use interplay_benchmark::{
    Entry, Leaderboard, Policy, RandomPolicy, SeedMetrics, TASKS, TestSplit, ZeroPolicy,
    run_policy, task,
};

/// Scripted references keep the protocol tests fast (no retargeting); the protocol mechanics
/// are the same for every data source.
fn scripted(id: &str) -> interplay_benchmark::LoadedTask {
    task(id)
        .expect("registered")
        .load(&["data.source=scripted".into(), "env.episode_s=0.3".into()])
        .expect("loads")
}

#[test]
fn ids_are_unique_versioned_and_unknown_ids_are_named() {
    let ids: BTreeSet<&str> = TASKS.iter().map(|t| t.id).collect();
    assert_eq!(ids.len(), TASKS.len());
    for id in &ids {
        let version = id.rsplit_once("-v").map(|(_, v)| v).unwrap_or("");
        assert!(
            !version.is_empty() && version.bytes().all(|b| b.is_ascii_digit()),
            "{id}"
        );
    }
    for want in [
        "InteractionTrack-H1-v0",
        "Hug-H1-v0",
        "Handshake-H1-v0",
        "LinkArms-H1-v0",
        "Dance-H1-v0",
        "InteractionTrack-InterX-H1-v0",
        "Hug-H1-v1",
        "Handshake-H1-v1",
        "InteractionTrack-H1-v1",
        "Handshake-G1-v0",
        "Handshake-H1G1-v0",
    ] {
        assert!(ids.contains(want), "{want}");
    }
    let err = task("Hug-H1-v9").expect_err("unknown").to_string();
    assert!(
        err.contains("Hug-H1-v9") && err.contains("Hug-H1-v0"),
        "{err}"
    );
}

#[test]
fn built_in_splits_are_disjoint_and_cover_each_category() {
    for info in TASKS {
        let TestSplit::Clips(test) = info.test else {
            continue;
        };
        let t = info.load(&[]).expect("loads");
        let train: BTreeSet<String> = t.train.experiment.data.clips.iter().cloned().collect();
        let test: BTreeSet<String> = test.iter().map(|s| (*s).to_owned()).collect();
        assert!(
            train.is_disjoint(&test),
            "{}: {:?}",
            info.id,
            train.intersection(&test)
        );
        // Every category has variants 00-04 in train and 05-06 in test.
        let category = |c: &String| c.rsplit_once('_').map(|(k, _)| k.to_owned());
        let train_cats: BTreeSet<_> = train.iter().filter_map(category).collect();
        let test_cats: BTreeSet<_> = test.iter().filter_map(category).collect();
        assert_eq!(train_cats, test_cats, "{}", info.id);
        assert_eq!(train.len(), 5 * train_cats.len(), "{}", info.id);
        assert_eq!(test.len(), 2 * test_cats.len(), "{}", info.id);
    }
}

#[test]
fn frozen_definitions_have_not_drifted() {
    let interx = fake_interx();
    for info in TASKS {
        let overrides: Vec<String> = match info.test {
            TestSplit::Clips(_) => Vec::new(),
            TestSplit::InterxOfficial => {
                vec![format!(
                    "data.path={}",
                    interx.path().join("motions").display()
                )]
            }
        };
        let t = info.load(&overrides).expect("loads");
        assert_eq!(
            t.definition_hash(),
            info.frozen_hash,
            "the definition of {} changed: a changed task needs a new version (-v1); \
             the definition is now:\n{}",
            info.id,
            serde_json::to_string_pretty(t.definition()).unwrap_or_default()
        );
    }
}

#[test]
fn the_physics_backend_is_part_of_a_definition_unless_it_is_the_frozen_rapier() {
    let info = task("Handshake-H1-v0").expect("registered");
    let rapier = info.load(&[]).expect("loads");
    assert_eq!(rapier.definition_hash(), info.frozen_hash);
    assert!(rapier.definition().pointer("/env/sim/backend").is_none());
    let articulated = info
        .load(&["env.sim.backend=articulated".to_owned()])
        .expect("loads");
    assert_eq!(
        articulated.definition().pointer("/env/sim/backend"),
        Some(&serde_json::json!("articulated"))
    );
    assert_ne!(articulated.definition_hash(), info.frozen_hash);
}

/// An Inter-X-shaped folder: three sequences (hug, handshake, wave) and the split files.
fn fake_interx() -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("tmp");
    let motions = dir.path().join("motions");
    for id in [
        "G001T000A000R000",
        "G001T000A001R000",
        "G001T000A002R000",
        "G002T000A000R001",
    ] {
        std::fs::create_dir_all(motions.join(id)).expect("mkdir");
    }
    let splits = dir.path().join("splits");
    std::fs::create_dir_all(&splits).expect("mkdir");
    std::fs::write(
        splits.join("train.txt"),
        "G001T000A000R000\nG001T000A002R000\nG009T000A000R000\n",
    )
    .expect("write");
    std::fs::write(
        splits.join("test.txt"),
        "# test\nG001T000A001R000\n\nG002T000A000R001\n",
    )
    .expect("write");
    dir
}

#[test]
fn interx_splits_follow_the_official_files_and_the_task_categories() {
    let dir = fake_interx();
    let info = task("InteractionTrack-InterX-H1-v0").expect("registered");
    let path = format!("data.path={}", dir.path().join("motions").display());
    let t = info.load(&[path]).expect("loads");
    // Wave (A002) is not a task category; G009 is listed but absent from the folder.
    assert_eq!(t.train.experiment.data.clips, vec!["G001T000A000R000"]);
    assert_eq!(t.test_clips, vec!["G001T000A001R000", "G002T000A000R001"]);
    // The definition does not depend on the user's folder.
    let other = fake_interx();
    let path = format!("data.path={}", other.path().join("motions").display());
    assert_eq!(
        info.load(&[path]).expect("loads").definition_hash(),
        t.definition_hash()
    );
    let err = info.load(&[]).err().expect("no data.path").to_string();
    assert!(err.contains("data.path"), "{err}");
}

#[test]
fn overrides_that_change_the_task_change_its_hash() {
    let info = task("Hug-H1-v0").expect("registered");
    let base = info.load(&[]).expect("loads").definition_hash();
    let training_only = info
        .load(&[
            "run.iterations=7".into(),
            "learner.ppo.learning_rate=0.01".into(),
        ])
        .expect("loads")
        .definition_hash();
    assert_eq!(
        base, training_only,
        "the training recipe is not part of the task"
    );
    let changed = info
        .load(&["env.episode_s=3.0".into()])
        .expect("loads")
        .definition_hash();
    assert_ne!(base, changed);
    // The built-in clips' content is part of the definition; scripted data has none.
    let digest = info.load(&[]).expect("loads").definition()["clips_digest"].clone();
    assert_eq!(digest.as_str().map(str::len), Some(64), "{digest}");
    let scripted = scripted("Hug-H1-v0");
    assert!(scripted.definition()["clips_digest"].is_null());
}

#[test]
fn protocol_runs_every_test_clip_the_fixed_number_of_times() {
    let t = scripted("Hug-H1-v0");
    let run = t.start_protocol().expect("starts");
    let clips = 2; // the scripted library: reach_hands, stand
    let result = run_policy(run, &mut ZeroPolicy).expect("runs");
    assert_eq!(
        result.report.all.episodes,
        clips * t.info.protocol.episodes_per_clip
    );
    assert_eq!(result.task, "Hug-H1-v0");
    assert_eq!(result.definition_hash, t.definition_hash());
    assert!(result.report.all.g_mpjpe_mm.is_finite());
}

#[test]
fn protocol_results_are_reproducible_for_a_policy_and_differ_between_policies() {
    let t = scripted("Hug-H1-v0");
    let eval = |p: &mut dyn Policy| {
        serde_json::to_value(run_policy(t.start_protocol().expect("starts"), p).expect("runs"))
            .expect("json")
    };
    let zero = eval(&mut ZeroPolicy);
    assert_eq!(zero, eval(&mut ZeroPolicy));
    let random = eval(&mut RandomPolicy::new(3));
    assert_eq!(random, eval(&mut RandomPolicy::new(3)));
    assert_ne!(zero["report"], random["report"]);
}

#[test]
fn a_policy_returning_the_wrong_shape_is_an_error() {
    struct Short;
    impl Policy for Short {
        fn name(&self) -> String {
            "short".into()
        }
        fn act(
            &mut self,
            _spec: &interplay_core::env::EnvSpec,
            _obs: &[f32],
        ) -> interplay_benchmark::Result<Vec<f32>> {
            Ok(vec![0.0; 3])
        }
    }
    let t = scripted("Dance-H1-v0");
    let err = run_policy(t.start_protocol().expect("starts"), &mut Short)
        .expect_err("wrong shape")
        .to_string();
    assert!(err.contains("short") && err.contains("3 actions"), "{err}");
}

fn metrics(seed: u64, success: f64, g: f64) -> SeedMetrics {
    SeedMetrics {
        seed,
        success_rate: success,
        g_mpjpe_mm: g,
        mpjpe_mm: g / 2.0,
        contact_f1: None,
    }
}

#[test]
fn leaderboard_rows_show_mean_and_student_t_interval() {
    // Three seeds 0.5, 0.6, 0.7: mean 0.6, s = 0.1, t(0.975, 2) = 4.302653,
    // half-width 4.302653 · 0.1 / √3 = 0.248414.
    assert_eq!(fmt_mean_ci(&[0.5, 0.6, 0.7], 3), "0.600 ± 0.248");
    assert_eq!(fmt_mean_ci(&[0.5], 3), "0.500");
    assert_eq!(fmt_mean_ci(&[], 3), "—");

    let dir = tempfile::tempdir().expect("tmp");
    let json = dir.path().join("leaderboard.json");
    let md = dir.path().join("leaderboard.md");
    let mut board = Leaderboard::load(&json).expect("missing file is empty");
    let entry = |method: &str, s: f64| Entry {
        task: "Hug-H1-v0".into(),
        definition_hash: "abcdef0123456789".into(),
        method: method.into(),
        seeds: vec![
            metrics(0, s, 100.0),
            metrics(1, s + 0.1, 120.0),
            metrics(2, s + 0.2, 140.0),
        ],
        budget_env_steps: 1000,
        hardware: "2 CPU cores".into(),
        date: "2026-12-14".into(),
        notes: String::new(),
    };
    board.upsert(entry("zero", 0.5));
    board.upsert(entry("ippo", 0.1));
    board.upsert(entry("zero", 0.5)); // replaces, does not duplicate
    assert_eq!(board.entries.len(), 2);
    assert_eq!(
        board.entries[0].method, "ippo",
        "sorted by task then method"
    );
    board.save(&json, Some(&md)).expect("saves");
    assert_eq!(Leaderboard::load(&json).expect("loads"), board);
    let text = std::fs::read_to_string(&md).expect("md");
    assert!(text.contains("## Hug-H1-v0"), "{text}");
    assert!(text.contains("| zero | 3 | 0.600 ± 0.248 |"), "{text}");
    assert!(text.contains("120.0 ± 49.7"), "{text}"); // s = 20: 4.302653·20/√3 = 49.68
    assert!(text.contains("`abcdef012345`"), "{text}");

    std::fs::write(&json, "{\n  \"entries\": [\n    {\"task\": 3}\n  ]\n}").expect("write");
    let err = Leaderboard::load(&json).expect_err("bad").to_string();
    assert!(
        err.contains("leaderboard.json") && err.contains("line 3"),
        "{err}"
    );
}

#[test]
fn a_grid_cell_of_a_task_trains_then_runs_the_protocol() {
    use interplay_experiment::run::Runner;
    let t = task("Dance-H1-v0")
        .expect("registered")
        .load(&[
            "data.source=scripted".into(),
            "env.episode_s=0.3".into(),
            "run.iterations=1".into(),
            "run.n_envs=1".into(),
            "run.eval_episodes=1".into(),
            "run.eval_video=false".into(),
            "learner.ppo.n_steps=8".into(),
            "learner.ppo.n_minibatches=1".into(),
            "learner.ppo.n_epochs=1".into(),
        ])
        .expect("loads");
    let dir = tempfile::tempdir().expect("tmp");
    let summary = interplay_benchmark::BenchmarkRunner
        .run(&t.train, dir.path(), 1)
        .expect("runs");
    let bench = &summary["benchmark"];
    assert_eq!(bench["episodes"], 4, "{summary}");
    let written: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("benchmark.json")).expect("benchmark.json"),
    )
    .expect("json");
    assert_eq!(written["task"], "Dance-H1-v0");
    assert_eq!(written["definition_hash"], t.definition_hash().as_str());
    assert_eq!(&written["report"]["all"], bench);
}

#[test]
fn a_new_rust_learner_trains_with_the_driver_and_is_evaluated_by_the_protocol() {
    use interplay_algos::trainer::{Algorithm, TrainOptions, train};
    use interplay_benchmark::TrainedPolicy;
    use interplay_core::env::VecMultiAgentEnv;
    use interplay_experiment::learner::{ConstantSearch, ConstantSearchParams};

    let t = scripted("Handshake-H1-v0");
    let mut env = interplay_experiment::data::build_env(&t.train, 2, false).expect("env");
    let params = ConstantSearchParams {
        sigma: 0.2,
        steps: 10,
    };
    let mut learner = ConstantSearch::new(env.spec(), 5, params);
    let dir = tempfile::tempdir().expect("tmp");
    let opts = TrainOptions {
        iterations: 6,
        run_dir: Some(dir.path().to_owned()),
        checkpoint_every: 3,
        progress: false,
    };
    let last = train(&mut learner, &mut env, &opts).expect("trains");
    assert_eq!(learner.iteration(), 6);
    // The (1+1) rule keeps the best candidate: its score bounds every candidate's.
    assert!(last["search/best_score"] >= last["search/candidate_score"]);
    let ckpt = dir.path().join("checkpoints/iter_000006.safetensors");
    let (saved, _) = ConstantSearch::load(&ckpt, env.spec()).expect("loads");
    assert_eq!(saved, learner);

    // The protocol loads the checkpoint through the learner registry (1 env, not 2).
    let run = t.start_protocol().expect("starts");
    let mut policy = TrainedPolicy::load(&ckpt, run.spec(), "constant-search").expect("policy");
    let result = run_policy(run, &mut policy).expect("runs");
    assert_eq!(result.policy, "constant-search");
    assert_eq!(result.report.all.episodes, 4);
}

#[test]
fn a_grid_of_task_runs_becomes_ippo_and_mappo_leaderboard_rows() {
    let dir = tempfile::tempdir().expect("tmp");
    let task_file = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../experiments/tasks/Dance-H1-v0.yaml");
    let grid_file = dir.path().join("g.yaml");
    let out = dir.path().join("runs");
    std::fs::write(
        &grid_file,
        format!(
            "name: tiny\nexperiments: [{}]\nseeds: [0, 1]\naxes:\n  learner.ppo.network.critic_input: [local, centralized]\n\
             set: [data.source=scripted, env.episode_s=0.3, run.iterations=1, run.n_envs=1, \
             run.eval_episodes=1, run.eval_video=false, learner.ppo.n_steps=8, learner.ppo.n_minibatches=1, \
             learner.ppo.n_epochs=1, run.output_dir={}]\n",
            task_file.display(),
            out.display()
        ),
    )
    .expect("write");
    let grid = interplay_experiment::load_grid(&grid_file, &[]).expect("grid");
    let options = interplay_experiment::GridOptions {
        workers: 1,
        threads: 1,
        force: false,
    };
    let outcomes =
        interplay_experiment::run_grid(&grid, &interplay_benchmark::BenchmarkRunner, &options);
    assert!(
        outcomes.iter().all(|o| o.status == "completed"),
        "{outcomes:?}"
    );
    let board_file = dir.path().join("leaderboard.json");
    let text = interplay_benchmark::commands::leaderboard_add_grid(
        &out.join("tiny.grid.json"),
        "tiny",
        &board_file,
    )
    .expect("adds");
    assert!(
        text.contains("Dance-H1-v0 ippo: 2 seeds") && text.contains("Dance-H1-v0 mappo: 2 seeds"),
        "{text}"
    );
    let board = Leaderboard::load(&board_file).expect("loads");
    let ippo = board.get("Dance-H1-v0", "ippo").expect("ippo row");
    assert_eq!(
        ippo.seeds.iter().map(|s| s.seed).collect::<Vec<_>>(),
        [0, 1]
    );
    assert!(ippo.budget_env_steps >= 8, "{}", ippo.budget_env_steps);
    assert!(dir.path().join("leaderboard.md").exists());
}

#[test]
fn the_leaderboard_has_protocol_baselines_for_every_task_at_its_frozen_definition() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(interplay_benchmark::commands::LEADERBOARD);
    let board = Leaderboard::load(&path).expect("leaderboard");
    assert!(!board.entries.is_empty(), "{} is missing", path.display());
    for info in TASKS {
        if !matches!(info.test, TestSplit::Clips(_)) {
            continue;
        }
        for method in ["zero-action", "random"] {
            let e = board
                .get(info.id, method)
                .unwrap_or_else(|| panic!("no {method} row for {}", info.id));
            assert_eq!(
                e.definition_hash, info.frozen_hash,
                "{} {method}: rerun `interplay benchmark baselines`",
                info.id
            );
            assert!(!e.seeds.is_empty() && !e.hardware.is_empty() && e.date.len() == 10);
        }
    }
    let md = std::fs::read_to_string(path.with_extension("md")).expect("leaderboard.md");
    assert_eq!(
        md,
        board.to_markdown(),
        "leaderboard.md is generated from leaderboard.json"
    );
}

/// The -v1 tasks are the README main job's env on their clips: everything the main job
/// (`experiments/quickstart.yaml`) sets for the robot, the retargeting and the env, except its
/// 4 s episodes of the first 120 frames of one clip. The G1 and H1 + G1 tasks are the same
/// against the main job on a G1 pair and on a mixed pair (`experiments/robots/*.yaml`).
#[test]
fn the_v1_tasks_are_the_main_jobs_env_on_their_clips() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    for (id, file) in [
        ("Handshake-H1-v1", "quickstart.yaml"),
        ("Hug-H1-v1", "quickstart.yaml"),
        ("InteractionTrack-H1-v1", "quickstart.yaml"),
        ("Handshake-G1-v0", "robots/g1-handshake.yaml"),
        ("Handshake-H1G1-v0", "robots/h1g1-handshake.yaml"),
    ] {
        let main_job = interplay_experiment::load(&root.join("experiments").join(file), &[])
            .expect("main job loads");
        let main_job = &main_job.experiment;
        let t = task(id).expect("registered").load(&[]).expect("loads");
        let e = &t.train.experiment;
        assert_eq!(e.robot, main_job.robot, "{id}: robot");
        assert_eq!(e.robots, main_job.robots, "{id}: robots");
        let mut retarget = e.retarget.clone();
        retarget.cache_dir = main_job.retarget.cache_dir.clone();
        assert_eq!(retarget, main_job.retarget, "{id}: retargeting");
        let mut env = e.env.clone();
        assert_eq!(env.episode_s, 10.0, "{id}: whole clips");
        env.episode_s = main_job.env.episode_s;
        assert_eq!(env, main_job.env, "{id}: env");
        assert_eq!(e.data.max_frames, None, "{id}: whole clips");
    }
}

/// A policy trained on a subset of the task's policy terms (the paper's proprioception-only
/// baselines) is evaluated on the task with those columns picked out; an env built with only
/// those terms gives the same episodes, so the metrics match exactly.
#[test]
fn a_policy_that_reads_fewer_terms_is_evaluated_on_the_tasks_observations() {
    use interplay_benchmark::TrainedPolicy;
    use interplay_experiment::run::OpenRun;
    // Proprioception and the robot's own targets, in another order than the task's.
    let own = "env.observations.policy=[ref_phase, base_ang_vel, projected_gravity, \
               joint_pos_rel, joint_vel, last_action, ref_joint_pos, ref_joint_vel, \
               ref_anchor_pos_b, ref_anchor_ori_b]";
    let tiny = [
        "data.source=scripted",
        "env.episode_s=0.3",
        "run.iterations=1",
        "run.n_envs=1",
        "run.eval_episodes=1",
        "run.eval_video=false",
        "learner.ppo.n_steps=8",
        "learner.ppo.n_minibatches=1",
        "learner.ppo.n_epochs=1",
    ];
    let with = |extra: &[&str]| -> Vec<String> {
        tiny.iter().chain(extra).map(|s| (*s).to_owned()).collect()
    };
    let info = task("Dance-H1-v0").expect("registered");
    let own_task = info.load(&with(&[own])).expect("loads");
    let dir = tempfile::tempdir().expect("tmp");
    let how = OpenRun {
        resume: false,
        force: false,
    };
    interplay_experiment::train::train_run(&own_task.train, dir.path(), how, false)
        .expect("trains");
    let ckpt = dir.path().join("checkpoints/iter_000001.safetensors");

    let full = info.load(&with(&[])).expect("loads");
    let run = full.start_protocol().expect("starts");
    let mut picked = TrainedPolicy::for_protocol(&ckpt, &run, "own").expect("policy");
    let picked = run_policy(run, &mut picked).expect("runs");
    assert_eq!(
        picked.policy,
        "own (reads 10 of the task's 15 policy terms)"
    );

    let run = own_task.start_protocol().expect("starts");
    let mut native = TrainedPolicy::load(&ckpt, run.spec(), "own").expect("policy");
    let native = run_policy(run, &mut native).expect("runs");
    assert_eq!(
        serde_json::to_value(&picked.report).expect("json"),
        serde_json::to_value(&native.report).expect("json"),
    );
    assert_eq!(picked.definition_hash, full.definition_hash());

    // A term the task does not offer is named.
    let dir = tempfile::tempdir().expect("tmp");
    let extra = info
        .load(&with(&["env.observations.policy=[agent_id, base_ang_vel]"]))
        .expect("loads");
    interplay_experiment::train::train_run(&extra.train, dir.path(), how, false).expect("trains");
    let run = full.start_protocol().expect("starts");
    let ckpt = dir.path().join("checkpoints/iter_000001.safetensors");
    let err = TrainedPolicy::for_protocol(&ckpt, &run, "x")
        .err()
        .expect("refused")
        .to_string();
    assert!(err.contains("agent_id"), "{err}");
}
