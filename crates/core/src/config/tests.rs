//! File-level tests of loading, layering and typed errors.

use std::path::Path;

use serde::Deserialize;
use serde_json::json;

use super::*;

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).expect("mkdir");
    }
    std::fs::write(&path, text).expect("write");
    path
}

#[derive(Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
struct Reward {
    weight: f64,
    #[serde(default)]
    std: Option<f64>,
}

#[derive(Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
struct Env {
    rewards: std::collections::BTreeMap<String, Reward>,
    #[serde(default)]
    episode_s: Option<f64>,
}

#[derive(Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
struct Schema {
    name: String,
    env: Env,
}

const BASE: &str = "name: base\nenv:\n  rewards:\n    pos:\n      weight: 1.0\n      std: 0.3\n    partner:\n      weight: 0.5\n  episode_s: 10\n";

#[test]
fn extends_merges_overlay_and_deletes_with_null() {
    let dir = tempfile::tempdir().expect("tmp");
    write(dir.path(), "presets/base.yaml", BASE);
    let ablation = write(
        dir.path(),
        "ablations/no_partner.yaml",
        "extends: ../presets/base.yaml\nname: ablation\nenv:\n  rewards:\n    partner: null\n    pos: {std: 0.5}\n",
    );
    let cfg = Config::load(&ablation).expect("load");
    let schema: Schema = cfg.deserialize().expect("typed");
    assert_eq!(schema.name, "ablation");
    assert_eq!(schema.env.rewards.len(), 1);
    assert_eq!(
        schema.env.rewards["pos"],
        Reward {
            weight: 1.0,
            std: Some(0.5)
        }
    );
    assert_eq!(schema.env.episode_s, Some(10.0));
    // Provenance: weight still comes from the base file, std from the overlay.
    assert_eq!(
        cfg.origin("env.rewards.pos.weight"),
        Some(&Origin::File {
            file: dir.path().join("ablations/../presets/base.yaml"),
            line: 5
        })
    );
    assert_eq!(
        cfg.origin("env.rewards.pos.std"),
        Some(&Origin::File {
            file: ablation.clone(),
            line: 6
        })
    );
}

#[test]
fn extends_list_applies_left_to_right_then_own_keys() {
    let dir = tempfile::tempdir().expect("tmp");
    write(dir.path(), "a.yaml", "x: 1\ny: 1\nz: 1\n");
    write(dir.path(), "b.yaml", "y: 2\nz: 2\n");
    let top = write(dir.path(), "top.yaml", "extends: [a.yaml, b.yaml]\nz: 3\n");
    let cfg = Config::load(top).expect("load");
    assert_eq!(cfg.value(), &json!({"x": 1, "y": 2, "z": 3}));
}

#[test]
fn unknown_key_names_file_path_and_line() {
    let dir = tempfile::tempdir().expect("tmp");
    let f = write(
        dir.path(),
        "bad.yaml",
        "name: x\nenv:\n  rewards:\n    pos:\n      weight: 1\n      sdt: 0.3\n",
    );
    let err = Config::load(&f)
        .expect("load")
        .deserialize::<Schema>()
        .expect_err("unknown");
    let text = err.to_string();
    assert!(
        text.starts_with(&format!("{}:6: env.rewards.pos.sdt:", f.display())),
        "{text}"
    );
    assert!(text.contains("unknown field `sdt`"), "{text}");
}

#[test]
fn wrong_type_names_file_path_and_line() {
    let dir = tempfile::tempdir().expect("tmp");
    let f = write(
        dir.path(),
        "bad.yaml",
        "name: x\nenv:\n  rewards: {}\n  episode_s: ten\n",
    );
    let err = Config::load(&f)
        .expect("load")
        .deserialize::<Schema>()
        .expect_err("type");
    let text = err.to_string();
    assert!(
        text.starts_with(&format!("{}:4: env.episode_s:", f.display())),
        "{text}"
    );
    assert!(text.contains("invalid type"), "{text}");
}

#[test]
fn missing_key_points_at_the_file() {
    let dir = tempfile::tempdir().expect("tmp");
    let f = write(dir.path(), "bad.yaml", "env:\n  rewards: {}\n");
    let err = Config::load(&f)
        .expect("load")
        .deserialize::<Schema>()
        .expect_err("missing");
    let text = err.to_string();
    assert!(text.contains("missing field `name`"), "{text}");
    assert!(text.starts_with(&f.display().to_string()), "{text}");
}

#[test]
fn missing_extends_target_names_entry_and_line() {
    let dir = tempfile::tempdir().expect("tmp");
    let f = write(
        dir.path(),
        "top.yaml",
        "name: t\nextends:\n  - nowhere.yaml\n",
    );
    let err = Config::load(&f).expect_err("missing");
    assert!(
        matches!(err, ConfigError::ExtendsMissing { line: 3, .. }),
        "{err:?}"
    );
    let text = err.to_string();
    assert!(
        text.contains("nowhere.yaml") && text.contains("not found"),
        "{text}"
    );
}

#[test]
fn extends_cycle_is_reported_with_the_chain() {
    let dir = tempfile::tempdir().expect("tmp");
    write(dir.path(), "a.yaml", "extends: b.yaml\nx: 1\n");
    write(dir.path(), "b.yaml", "extends: c.yaml\n");
    write(dir.path(), "c.yaml", "extends: a.yaml\n");
    let err = Config::load(dir.path().join("a.yaml")).expect_err("cycle");
    let ConfigError::ExtendsCycle { chain, line, .. } = &err else {
        panic!("expected a cycle, got {err:?}");
    };
    assert_eq!(*line, 1);
    assert_eq!(chain.len(), 4, "a -> b -> c -> a");
    assert!(err.to_string().contains("cycle"));
}

#[test]
fn diamond_extends_is_not_a_cycle() {
    let dir = tempfile::tempdir().expect("tmp");
    write(dir.path(), "base.yaml", "x: 0\n");
    write(dir.path(), "l.yaml", "extends: base.yaml\nl: 1\n");
    write(dir.path(), "r.yaml", "extends: base.yaml\nr: 1\n");
    let top = write(dir.path(), "top.yaml", "extends: [l.yaml, r.yaml]\n");
    assert_eq!(
        Config::load(top).expect("diamond").value(),
        &json!({"x": 0, "l": 1, "r": 1})
    );
}

#[test]
fn overrides_replace_merge_and_delete() {
    let dir = tempfile::tempdir().expect("tmp");
    let f = write(dir.path(), "base.yaml", BASE);
    let cfg = Config::load_with_overrides(
        &f,
        &[
            "env.rewards.pos.weight=2.5",
            "env.rewards.partner=null",
            "env.rewards.new={weight: 3}",
        ],
    )
    .expect("load");
    let schema: Schema = cfg.deserialize().expect("typed");
    assert_eq!(schema.env.rewards["pos"].weight, 2.5);
    assert_eq!(schema.env.rewards["new"].weight, 3.0);
    assert!(!schema.env.rewards.contains_key("partner"));
    let origin = cfg
        .origin("env.rewards.pos.weight")
        .expect("origin")
        .to_string();
    assert_eq!(origin, "--set env.rewards.pos.weight=2.5");
}

#[test]
fn override_type_error_names_the_override() {
    let dir = tempfile::tempdir().expect("tmp");
    let f = write(dir.path(), "base.yaml", BASE);
    let cfg = Config::load_with_overrides(&f, &["env.episode_s=long"]).expect("load");
    let text = cfg.deserialize::<Schema>().expect_err("type").to_string();
    assert!(
        text.starts_with("--set env.episode_s=long: env.episode_s:"),
        "{text}"
    );
}

#[test]
fn syntax_error_names_file_and_line() {
    let dir = tempfile::tempdir().expect("tmp");
    let f = write(dir.path(), "bad.yaml", "name: x\nenv: [1, 2\n");
    let err = Config::load(&f).expect_err("syntax");
    assert!(
        matches!(err, ConfigError::Syntax { line: Some(_), .. }),
        "{err:?}"
    );
    assert!(err.to_string().starts_with(&f.display().to_string()));
}

#[test]
fn top_level_must_be_a_map() {
    let err = Config::from_yaml_str("- 1\n- 2\n", "list.yaml").expect_err("list");
    assert!(err.to_string().contains("mapping"), "{err}");
}

#[test]
fn hash_is_stable_across_key_order_and_changes_with_content() {
    let a = Config::from_yaml_str("a: 1\nb: {c: 2, d: [1, 2]}\n", "a.yaml").expect("a");
    let b = Config::from_yaml_str("b: {d: [1, 2], c: 2}\na: 1\n", "b.yaml").expect("b");
    let c = Config::from_yaml_str("a: 1\nb: {c: 3, d: [1, 2]}\n", "c.yaml").expect("c");
    assert_eq!(a.hash(), b.hash());
    assert_ne!(a.hash(), c.hash());
    assert_eq!(a.hash().len(), 64);
    // Independent check: the canonical text of a known value, hashed by hand.
    let expected = Sha256::digest(br#"{"a":1,"b":{"c":2,"d":[1,2]}}"#);
    let expected: String = expected.iter().map(|x| format!("{x:02x}")).collect();
    assert_eq!(a.hash(), expected);
}

#[test]
fn printed_yaml_parses_back_to_the_same_value() {
    let dir = tempfile::tempdir().expect("tmp");
    let f = write(dir.path(), "base.yaml", BASE);
    let cfg = Config::load(&f).expect("load");
    let again = Config::from_yaml_str(&cfg.to_yaml(), "printed.yaml").expect("reparse");
    assert_eq!(again.value(), cfg.value());
    assert_eq!(again.hash(), cfg.hash());
}

#[test]
fn locate_finds_a_named_value_under_the_nearest_key() {
    let text = "name: r\nfeet:\n  - left\n  - right\nkps:\n  - {name: hand, parent: elbow}\n  - {name: head, parent: torso}\njoints:\n  knee: {kp: 1}\n";
    let cfg = Config::from_yaml_str(text, "r.yaml").expect("parse");
    let line = |key: &str, value: &str| match cfg.locate(key, value) {
        Some(Origin::File { line, .. }) => *line,
        other => panic!("{key} {value}: {other:?}"),
    };
    // A list item by its value, under an existing key.
    assert_eq!(line("feet", "right"), 4);
    // A key path that is not in the file (`kps.head` is `kps.1`): the nearest ancestor, and
    // the entry under it holding the value.
    assert_eq!(line("kps.head", "torso"), 7);
    assert_eq!(line("kps.head", "head"), 7);
    // No value matches: the key itself.
    assert_eq!(line("joints.knee", "knee"), 9);
    assert_eq!(line("joints", "joints:"), 8);
    assert!(cfg.locate("nothing.here", "x").is_none());
    // The nearest origin of a list item written with brackets is the item's own line.
    let nearest = |key: &str| match cfg.nearest_origin(key) {
        Some(Origin::File { line, .. }) => *line,
        other => panic!("{key}: {other:?}"),
    };
    assert_eq!(nearest("feet[1]"), 4);
    assert_eq!(nearest("kps[0].parent"), 6);
    assert_eq!(nearest("joints.knee.kd"), 9);
    assert!(cfg.nearest_origin("nothing.here").is_none());
}

const MOVED: &[MovedKey] = &[MovedKey {
    old: "algo",
    new: "learner.ppo",
}];

#[test]
fn an_old_name_is_read_at_the_new_place_with_its_layers_precedence_and_line() {
    let dir = tempfile::tempdir().expect("tmp");
    // The base uses the new name; the file on top still uses the old one.
    write(
        dir.path(),
        "base.yaml",
        "learner:\n  name: ppo\n  ppo:\n    lr: 1.0\n    epochs: 5\n",
    );
    let top = write(
        dir.path(),
        "top.yaml",
        "extends: base.yaml\nname: x\nalgo:\n  lr: 2.0\n",
    );
    let cfg = Config::load_with_moved_keys(&top, &["algo.epochs=7"], MOVED).expect("load");
    assert_eq!(
        cfg.value()["learner"],
        json!({"name": "ppo", "ppo": {"lr": 2.0, "epochs": 7}})
    );
    assert!(cfg.value().get("algo").is_none());
    let origin = cfg.origin("learner.ppo.lr").expect("origin").to_string();
    assert!(origin.ends_with("top.yaml:4"), "{origin}");
    let uses: Vec<String> = cfg
        .old_names()
        .iter()
        .map(|u| u.origin.as_ref().expect("origin").to_string())
        .collect();
    assert_eq!(uses.len(), 2, "{uses:?}");
    assert!(uses[0].ends_with("top.yaml:3"), "{uses:?}");
    assert_eq!(uses[1], "--set algo.epochs=7");
    // An override under the new name wins over a layer under the old one.
    let cfg = Config::load_with_moved_keys(&top, &["learner.ppo.lr=3.0"], MOVED).expect("load");
    assert_eq!(cfg.value()["learner"]["ppo"]["lr"], 3.0);
}

#[test]
fn a_moved_section_hashes_as_it_did_at_its_old_place() {
    let dir = tempfile::tempdir().expect("tmp");
    let old = write(
        dir.path(),
        "old.yaml",
        "name: x\nlearner:\n  name: ppo\nalgo:\n  lr: 2.0\n",
    );
    let new = write(
        dir.path(),
        "new.yaml",
        "name: x\nlearner:\n  name: ppo\n  ppo:\n    lr: 2.0\n",
    );
    // The hash of the old file read without any move is the published one.
    let published = Config::load(&old).expect("old").hash();
    let from_new = Config::load_with_moved_keys(&new, &[] as &[&str], MOVED).expect("new");
    let from_old = Config::load_with_moved_keys(&old, &[] as &[&str], MOVED).expect("old");
    assert_eq!(from_new.hash(), published);
    assert_eq!(from_old.hash(), published);
    assert_eq!(from_new.value(), from_old.value());
    // A parent left empty by the move back is not part of the hash either.
    let only_old = write(dir.path(), "a.yaml", "algo:\n  lr: 2.0\n");
    let only_new = write(dir.path(), "b.yaml", "learner:\n  ppo:\n    lr: 2.0\n");
    assert_eq!(
        Config::load_with_moved_keys(&only_new, &[] as &[&str], MOVED)
            .expect("b")
            .hash(),
        Config::load(&only_old).expect("a").hash()
    );
    // Without moves, the two layouts are different configs.
    assert_ne!(Config::load(&new).expect("new").hash(), published);
}

#[test]
fn both_names_in_one_layer_are_an_error_naming_the_line() {
    let dir = tempfile::tempdir().expect("tmp");
    let f = write(
        dir.path(),
        "both.yaml",
        "learner:\n  ppo:\n    lr: 1.0\nalgo:\n  lr: 2.0\n",
    );
    let err = Config::load_with_moved_keys(&f, &[] as &[&str], MOVED)
        .expect_err("both")
        .to_string();
    assert!(err.contains("both.yaml:4"), "{err}");
    assert!(
        err.contains("`algo` is the old name of `learner.ppo`"),
        "{err}"
    );
    let text = "algo:\n  lr: 1.0\nlearner: ppo\n";
    let err = Config::from_yaml_str_with_moved_keys(text, "inline.yaml", MOVED)
        .expect_err("learner is not a map")
        .to_string();
    assert!(err.contains("inline.yaml:1"), "{err}");
}
