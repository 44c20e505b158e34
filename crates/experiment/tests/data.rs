//! Retargeted human clips as the data source: selection, errors, cache reuse.

#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may panic

use std::path::{Path, PathBuf};

use interplay_experiment::data::{load_clips, references};
use interplay_experiment::load;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// An experiment over base.yaml with quick retargeting of short clips into `cache`.
fn quick(dir: &Path, extra: &str) -> PathBuf {
    let base = root().join("experiments/base.yaml");
    let quick = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/quick_retarget.yaml");
    let text = format!(
        "extends: [{}, {}]\nname: t\n{extra}",
        base.display(),
        quick.display()
    );
    let path = dir.join("e.yaml");
    std::fs::write(&path, text).unwrap();
    path
}

fn cache_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        if e.path().is_dir() {
            out.extend(cache_files(&e.path()));
        } else {
            out.push(e.path());
        }
    }
    out.sort();
    out
}

#[test]
fn library_clips_retarget_into_reference_pairs_and_the_cache_is_reused() {
    let dir = tempfile::tempdir().unwrap();
    let f = quick(
        dir.path(),
        "data:\n  clips: [handshake_00, hug_01]\nretarget:\n  method: phc\n  cache_dir: cache\n",
    );
    let exp = load(&f, &[]).unwrap();
    let robot = &exp.resolved.robots[0];
    let pairs = references(&exp).unwrap();
    assert_eq!(pairs.len(), 2);
    assert_eq!(pairs[0].name, "handshake_00");
    assert_eq!(pairs[1].category, "hug");
    for p in &pairs {
        assert_eq!(p.fps, 30.0);
        for a in &p.agents {
            assert_eq!(a.frames(), 12);
            assert_eq!(a.q.len(), 12 * robot.model.dof());
            assert_eq!(a.contact[0].len(), robot.model.links.len());
        }
    }
    let files = cache_files(&dir.path().join("cache"));
    assert_eq!(files.len(), 4, "{files:?}");
    assert!(
        files
            .iter()
            .any(|f| f.to_string_lossy().contains("handshake_00/phc-"))
    );
    // A cache hit reads the entries and writes nothing (a recomputation would publish new
    // files over them).
    let stamp = |files: &[std::path::PathBuf]| -> Vec<_> {
        files
            .iter()
            .map(|f| std::fs::metadata(f).unwrap().modified().unwrap())
            .collect()
    };
    let before = stamp(&files);
    let again = references(&exp).unwrap();
    assert_eq!(again, pairs, "the cached pairs are the computed ones");
    assert_eq!(cache_files(&dir.path().join("cache")), files);
    assert_eq!(stamp(&files), before, "a cache hit rewrites nothing");
    // Another method is another cache entry.
    let other = load(&f, &["retarget.method=direct_copy".into()]).unwrap();
    let copied = references(&other).unwrap();
    assert_ne!(copied[0].agents[0].q, pairs[0].agents[0].q);
    assert_eq!(cache_files(&dir.path().join("cache")).len(), 8);
}

#[test]
fn categories_and_all_expand_and_unknown_clips_are_named_with_line() {
    let dir = tempfile::tempdir().unwrap();
    let f = quick(dir.path(), "data:\n  clips: [high_five, high_five_02]\n");
    let exp = load(&f, &[]).unwrap();
    let names: Vec<String> = load_clips(&exp)
        .unwrap()
        .into_iter()
        .map(|c| c.name)
        .collect();
    assert_eq!(names.len(), 7, "{names:?}");
    assert_eq!(names[2], "high_five_02");
    let f = quick(dir.path(), "data:\n  clips: [hug_00, wave]\n");
    let exp = load(&f, &[]).unwrap();
    let text = load_clips(&exp).unwrap_err().to_string();
    assert!(text.contains("data.clips.1"), "{text}");
    assert!(text.contains("`wave`"), "{text}");
    assert!(text.contains("e.yaml:"), "{text}");
}

#[test]
fn unknown_method_is_an_error_naming_file_key_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let f = quick(dir.path(), "retarget:\n  method: gmr\n");
    let text = load(&f, &[]).unwrap_err().to_string();
    assert!(text.contains("retarget.method"), "{text}");
    assert!(text.contains("gmr"), "{text}");
    assert!(text.contains("e.yaml:"), "{text}");
}

#[test]
fn clip_folders_need_a_path_and_load_npz_clips() {
    let dir = tempfile::tempdir().unwrap();
    let f = quick(dir.path(), "data:\n  source: clips\n");
    // The experiment's validation (that of `config check`) already refuses it.
    let text = load(&f, &[]).unwrap_err().to_string();
    assert!(
        text.contains("data.source") && text.contains("data.path"),
        "{text}"
    );
    let clips = dir.path().join("clips");
    std::fs::create_dir_all(&clips).unwrap();
    let clip = interplay_human::library::by_name("push_03").unwrap();
    interplay_human::loaders::clip_npz::save_clip(&clip, &clips.join("push_03.npz")).unwrap();
    let f = quick(
        dir.path(),
        "data:\n  source: clips\n  path: clips\n  clips: [push]\n",
    );
    let loaded = load_clips(&load(&f, &[]).unwrap()).unwrap();
    assert_eq!(loaded.len(), 1);
    assert_eq!(loaded[0].category, "push");
    assert_eq!(loaded[0].num_frames(), 12, "cropped by data.max_frames");
}

#[test]
fn evaluation_starts_at_frame_zero_collides_and_observes_without_noise() {
    use interplay_envs::obs::ObsTermSpec;
    use interplay_envs::sampling::{ClipOrder, PhaseSampling};
    let exp = load(&root().join("experiments/baselines/hover.yaml"), &[]).unwrap();
    let mut train = exp.experiment.env.clone();
    assert!(!train.sim.robot_collision);
    // A training-time solo phase never reaches the evaluation.
    train.curriculum.solo_iterations = Some(100);
    let noisy = |c: &interplay_envs::EnvConfig| {
        c.observations
            .policy
            .iter()
            .filter(|s| matches!(s, ObsTermSpec::WithNoise { .. }))
            .count()
    };
    assert_eq!(noisy(&train), 6);
    let eval = interplay_experiment::data::eval_config(train.clone());
    assert_eq!(noisy(&eval), 0);
    assert_eq!(
        eval.observations.policy.len(),
        train.observations.policy.len()
    );
    assert_eq!(
        eval.observations.policy[0],
        ObsTermSpec::Name("base_ang_vel".into())
    );
    assert_eq!(eval.reset.sampling, PhaseSampling::Start);
    assert_eq!(eval.reset.clip_order, ClipOrder::RoundRobin);
    assert!(eval.sim.robot_collision);
    assert_eq!(eval.curriculum.solo_iterations, None);
    assert_eq!(eval.rewards, train.rewards);
}

#[test]
fn a_clip_named_like_a_path_stays_inside_the_cache() {
    // The retarget cache names a folder after the clip's meta name (issue 18: `../../../x`
    // wrote outside the cache); it is made one safe file name.
    let dir = tempfile::tempdir().unwrap();
    let clips = dir.path().join("clips");
    std::fs::create_dir_all(&clips).unwrap();
    let mut clip = interplay_human::library::by_name("push_03").unwrap();
    clip.name = "../../../escaped".into();
    interplay_human::loaders::clip_npz::save_clip(&clip, &clips.join("push_99.npz")).unwrap();
    let f = quick(
        dir.path(),
        "data:\n  source: clips\n  path: clips\n  clips: [push]\nretarget:\n  method: direct_copy\n  cache_dir: a/b/cache\n",
    );
    let exp = load(&f, &[]).unwrap();
    references(&exp).unwrap();
    let cache = dir.path().join("a/b/cache");
    let files = cache_files(&cache);
    assert!(!files.is_empty());
    assert!(
        files
            .iter()
            .all(|f| f.starts_with(cache.join("___.._.._escaped"))),
        "{files:?}"
    );
    assert!(
        !dir.path().join("escaped").exists(),
        "where `a/b/cache/../../../escaped` is"
    );
}

#[test]
fn a_held_out_clip_that_is_also_a_training_clip_is_refused_at_its_line() {
    let dir = tempfile::tempdir().unwrap();
    // `push` selects push_00 ... push_06, so push_05 is a training clip.
    let f = quick(
        dir.path(),
        "data:\n  clips: [push]\n  test_clips:\n    - hug_05\n    - push_05\n",
    );
    let err = load(&f, &[]).unwrap_err().to_string();
    assert!(err.contains("data.test_clips"), "{err}");
    assert!(err.contains("`push_05` is also a training clip"), "{err}");
    assert!(err.contains("e.yaml"), "the file is named: {err}");
    let f = quick(
        dir.path(),
        "data:\n  clips: [push_00]\n  test_clips: [nope_99]\n",
    );
    let err = load(&f, &[]).unwrap_err().to_string();
    assert!(err.contains("data.test_clips.0"), "{err}");
    assert!(err.contains("`nope_99` matches no clip"), "{err}");
}

#[test]
fn the_final_policy_is_also_evaluated_on_the_held_out_clips() {
    use interplay_experiment::learner::load_for_eval;
    use interplay_experiment::train::{build_env, evaluate, train_experiment};
    let dir = tempfile::tempdir().unwrap();
    let sets = "run:\n  iterations: 1\n  n_envs: 1\n  threads: 1\n  eval_episodes: 2\n  eval_video: false\n\
                learner:\n  ppo:\n    n_steps: 4\n    n_minibatches: 1\nenv:\n  episode_s: 0.2\n";
    let f = quick(
        dir.path(),
        &format!("data:\n  clips: [push_00]\n  test_clips: [hug_05, push_05]\n{sets}"),
    );
    let exp = load(&f, &[]).unwrap();
    let run = dir.path().join("run");
    std::fs::create_dir_all(&run).unwrap();
    let summary = train_experiment(&exp, &run, false).unwrap();
    let test: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("test_eval.json")).unwrap())
            .unwrap();
    let cats: Vec<&String> = test["per_category"].as_object().unwrap().keys().collect();
    assert_eq!(cats, ["hug", "push"], "one episode of each held-out clip");
    assert_eq!(summary["test"]["episodes"], 2);

    // A second way to the same numbers: an experiment that trains on the held-out clips,
    // built by hand, evaluating the run's final checkpoint.
    let by_hand = quick(
        dir.path(),
        &format!("data:\n  clips: [hug_05, push_05]\n{sets}"),
    );
    let by_hand = load(&by_hand, &[]).unwrap();
    let mut env = build_env(&by_hand, 1, true).unwrap();
    let (ckpt, _) = interplay_algos::checkpoint::latest_valid(&run.join("checkpoints"));
    let policy = load_for_eval(
        &ckpt.unwrap().0,
        interplay_core::env::VecMultiAgentEnv::spec(&env),
    )
    .unwrap();
    let report = evaluate(policy.as_ref(), &mut env, 0, 2).unwrap();
    assert_eq!(
        serde_json::to_value(&report.all).unwrap(),
        summary["test"],
        "the held-out evaluation differs from evaluating the checkpoint on those clips"
    );
}
