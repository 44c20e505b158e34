//! Loading experiment files: typing errors and validation errors name file, key and line.

use std::path::Path;

use super::*;

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).expect("write");
    path
}

#[test]
fn minimal_file_gets_defaults() {
    let dir = tempfile::tempdir().expect("tmp");
    let f = write(dir.path(), "e.yaml", "name: demo\n");
    let loaded = load(&f, &[]).expect("loads");
    assert_eq!(loaded.experiment.robot.name, "h1");
    assert_eq!(loaded.experiment.run.seeds, vec![0]);
}

#[test]
fn unknown_robot_is_named_with_line() {
    let dir = tempfile::tempdir().expect("tmp");
    let f = write(dir.path(), "e.yaml", "name: demo\nrobot:\n  name: t800\n");
    let text = load(&f, &[]).expect_err("t800").to_string();
    assert!(
        text.starts_with(&format!("{}:3: robot.name:", f.display())),
        "{text}"
    );
    assert!(text.contains("`t800`") && text.contains("h1, g1"), "{text}");
}

#[test]
fn empty_seed_list_is_rejected() {
    let dir = tempfile::tempdir().expect("tmp");
    let f = write(dir.path(), "e.yaml", "name: demo\nrun:\n  seeds: []\n");
    let text = load(&f, &[]).expect_err("no seeds").to_string();
    assert!(text.contains("run.seeds"), "{text}");
}

#[test]
fn urdf_paths_resolve_relative_to_the_file_that_set_them() {
    let dir = tempfile::tempdir().expect("tmp");
    std::fs::create_dir_all(dir.path().join("sub")).expect("mkdir");
    let f = write(
        dir.path(),
        "sub/e.yaml",
        "name: demo\nrobot:\n  urdf: model/r.urdf\n  config: model/r.yaml\n",
    );
    let err = load(&f, &[]).expect_err("missing urdf");
    let text = err.to_string();
    assert!(text.contains("robot.urdf"), "{text}");
    let config = Config::load(&f).expect("config");
    let resolved = crate::resolve_path(
        &config,
        "robot.urdf",
        Path::new("model/r.urdf"),
        &Default::default(),
    );
    assert_eq!(resolved, dir.path().join("sub/model/r.urdf"));
}

#[test]
fn override_can_fix_a_bad_value() {
    let dir = tempfile::tempdir().expect("tmp");
    let f = write(dir.path(), "e.yaml", "name: demo\nrobot:\n  name: t800\n");
    let loaded = load(&f, &["robot.name=h1".into()]).expect("override fixes it");
    assert_eq!(loaded.experiment.robot.name, "h1");
}

#[test]
fn constant_search_settings_default_and_reject_bad_values() {
    use crate::learner::ConstantSearchParams;
    let d = ConstantSearchParams::from_value(&serde_json::json!({})).expect("defaults");
    assert_eq!((d.sigma, d.steps), (0.1, 100));
    let p = ConstantSearchParams::from_value(&serde_json::json!({"steps": 7})).expect("steps");
    assert_eq!((p.sigma, p.steps), (0.1, 7));
    for (bad, key, says) in [
        (
            serde_json::json!({"sigma": 0.0}),
            Some("sigma"),
            "must be > 0",
        ),
        (
            serde_json::json!({"steps": 0}),
            Some("steps"),
            "must be at least 1",
        ),
        (
            serde_json::json!({"step": 3}),
            Some("step"),
            "unknown field `step`",
        ),
        (serde_json::json!([1]), None, "expected a map of settings"),
        (
            serde_json::json!({"steps": "many"}),
            Some("steps"),
            "invalid type",
        ),
    ] {
        let e = ConstantSearchParams::from_value(&bad).expect_err("bad");
        assert_eq!(e.key.as_deref(), key, "{bad}: {e}");
        assert!(e.message.contains(says), "{bad}: {e}");
    }
}

#[test]
fn the_learner_section_names_a_registered_learner_with_the_line_of_the_key() {
    let dir = tempfile::tempdir().expect("tmp");
    let file = dir.path().join("e.yaml");
    std::fs::write(&file, "name: e\nlearner:\n  name: sac\n").expect("write");
    let e = crate::load(&file, &[]).expect_err("unknown learner");
    let text = e.to_string();
    assert!(text.contains("e.yaml:3"), "{text}");
    assert!(
        text.contains("learner.name") && text.contains("constant_search"),
        "{text}"
    );
    std::fs::write(
        &file,
        "name: e\nlearner:\n  name: constant_search\n  constant_search: {steps: 5}\n",
    )
    .expect("write");
    let exp = crate::load(&file, &[]).expect("loads").experiment;
    assert_eq!(exp.learner.params(), serde_json::json!({"steps": 5}));
}

#[test]
fn ppo_settings_load_from_learner_ppo_and_from_their_old_name_with_one_hash() {
    let dir = tempfile::tempdir().expect("tmp");
    let new = dir.path().join("new.yaml");
    let old = dir.path().join("old.yaml");
    std::fs::write(
        &new,
        "name: e\nlearner:\n  ppo:\n    learning_rate: 3.0e-4\n    network: {actor_hidden: [32]}\n",
    )
    .expect("write");
    std::fs::write(
        &old,
        "name: e\nalgo:\n  learning_rate: 3.0e-4\n  network: {actor_hidden: [32]}\n",
    )
    .expect("write");
    let (a, b) = (
        crate::load(&new, &[]).expect("new"),
        crate::load(&old, &[]).expect("old"),
    );
    assert_eq!(a.experiment, b.experiment);
    assert_eq!(a.experiment.learner.ppo.learning_rate, 3.0e-4);
    assert_eq!(a.experiment.learner.ppo.network.actor_hidden, vec![32]);
    assert_eq!(a.experiment.learner.params()["learning_rate"], 3.0e-4);
    assert!(a.config.old_names().is_empty());
    assert_eq!(b.config.old_names().len(), 1);
    // One config, one hash: the one the old layout always had.
    let published = Config::load(&old).expect("plain").hash();
    assert_eq!(
        (a.config.hash(), b.config.hash()),
        (published.clone(), published)
    );
    // An old-name override over a new-name file wins, as any later layer does.
    let c = crate::load(&new, &["algo.learning_rate=1.0e-3".into()]).expect("override");
    assert_eq!(c.experiment.learner.ppo.learning_rate, 1.0e-3);
}

#[test]
fn a_run_directorys_config_keeps_its_relative_paths_pointing_where_they_did() {
    let dir = tempfile::tempdir().expect("tmp");
    let exp_dir = dir.path().join("experiments");
    std::fs::create_dir_all(&exp_dir).expect("mkdir");
    let file = exp_dir.join("e.yaml");
    std::fs::write(
        &file,
        "name: e\nretarget:\n  cache_dir: ../cache\nrun:\n  output_dir: ../runs\n",
    )
    .expect("write");
    let exp = crate::load(&file, &[]).expect("load");
    let cache = std::path::absolute(exp_dir.join("../cache")).expect("abs");
    assert_eq!(exp.resolved.cache_dir.as_deref(), Some(cache.as_path()));
    let run = crate::run::run_dir(&exp, "seed0");
    let _lock = crate::run::open_run(&exp, &run, Default::default()).expect("open");
    // Read back from the run directory, `../cache` would be beside the run's folder.
    let plain = crate::load(&run.join("config.resolved.yaml"), &[]).expect("plain");
    assert_eq!(plain.resolved.cache_dir, Some(run.join("../cache")));
    let from_run = crate::load_run(&run, &[]).expect("run");
    assert_eq!(
        from_run.resolved.cache_dir.as_deref(),
        Some(cache.as_path())
    );
    assert_eq!(from_run.config.hash(), exp.config.hash());
    // A path an override gives is the override's.
    let moved = crate::load_run(&run, &["retarget.cache_dir=/elsewhere".into()]).expect("set");
    assert_eq!(moved.resolved.cache_dir, Some(PathBuf::from("/elsewhere")));
    // A run written before the anchors existed still loads (paths against the run folder).
    std::fs::remove_file(run.join(crate::RUN_PATHS_FILE)).expect("rm");
    let old = crate::load_run(&run, &[]).expect("old run");
    assert_eq!(old.resolved.cache_dir, Some(run.join("../cache")));
}
