//! Hostile input to the config loader: clear errors, never a panic (issue 18).

use std::path::{Path, PathBuf};

use interplay_core::config::{Config, Override};
use proptest::prelude::*;

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).expect("write");
    path
}

#[test]
fn an_empty_set_value_is_an_error_not_a_delete() {
    let err = Override::parse("run.iterations=").expect_err("empty");
    assert!(err.to_string().contains("empty value"), "{err}");
}

#[test]
fn a_set_that_replaces_a_section_with_a_value_is_an_error() {
    let dir = tempfile::tempdir().expect("tmp");
    let f = write(
        dir.path(),
        "a.yaml",
        "run:\n  iterations: 3\n  seeds: [0]\nenv:\n  rewards:\n    pos: null\n",
    );
    for bad in ["run=3", "run=[1]", "run.iterations.x=1", "run.seeds.0=1"] {
        let err = Config::load_with_overrides(&f, &[bad]).expect_err(bad);
        let text = err.to_string();
        assert!(text.contains("would replace"), "{bad}: {text}");
        assert!(text.contains("a.yaml:"), "names where it was set: {text}");
    }
    // Values replace values, sections merge into sections, null goes either way.
    for ok in [
        "run.iterations=4",
        "run={iterations: 5}",
        "run.seeds=[1, 2]",
        "env.rewards.pos={weight: 1}",
        "env.rewards=null",
        "new.section.key=1",
    ] {
        Config::load_with_overrides(&f, &[ok]).expect(ok);
    }
}

#[test]
fn extends_of_a_device_a_folder_or_a_huge_file_is_an_error() {
    let dir = tempfile::tempdir().expect("tmp");
    let big = write(dir.path(), "big.yaml", &"# x\n".repeat(300_000));
    let cases = [
        ("/dev/zero", "not a regular file"),
        (".", "not a regular file"),
        (big.to_str().expect("utf8"), "limit"),
    ];
    for (target, want) in cases {
        let f = write(dir.path(), "child.yaml", &format!("extends: {target}\n"));
        let err = Config::load(&f).expect_err(target);
        assert!(err.to_string().contains(want), "{target}: {err}");
    }
}

/// Arbitrary YAML-ish text: the characters YAML gives meaning to, and some that it does not.
fn yamlish() -> impl Strategy<Value = String> {
    proptest::collection::vec(
        prop_oneof![
            Just("a".to_string()),
            Just("b".to_string()),
            Just(":".to_string()),
            Just(" ".to_string()),
            Just("\n".to_string()),
            Just("- ".to_string()),
            Just("[".to_string()),
            Just("]".to_string()),
            Just("{".to_string()),
            Just("}".to_string()),
            Just(",".to_string()),
            Just("&x ".to_string()),
            Just("*x".to_string()),
            Just("!!str ".to_string()),
            Just("'".to_string()),
            Just("\"".to_string()),
            Just("extends: ".to_string()),
            Just("1e999".to_string()),
            Just("<<: ".to_string()),
            Just("\t".to_string()),
            "[ -~]{0,4}",
        ],
        0..40,
    )
    .prop_map(|parts| parts.concat())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    /// The parser and the `extends` resolution return a config or a typed error.
    #[test]
    fn config_files_never_panic(text in yamlish(), parent in yamlish()) {
        let dir = tempfile::tempdir().expect("tmp");
        write(dir.path(), "parent.yaml", &parent);
        let f = write(dir.path(), "child.yaml", &format!("extends: parent.yaml\n{text}"));
        let _ = Config::load(&f);
        let f = write(dir.path(), "plain.yaml", &text);
        if let Ok(c) = Config::load(&f) {
            // Hash and printing are total on what loads.
            let _ = (c.hash(), c.to_yaml());
        }
    }

    /// `--set` parsing and application on any text.
    #[test]
    fn set_overrides_never_panic(key in "[a-z.]{0,12}", value in yamlish()) {
        let dir = tempfile::tempdir().expect("tmp");
        let f = write(dir.path(), "a.yaml", "run:\n  iterations: 3\nenv:\n  rewards: {pos: {weight: 1}}\n");
        let text = format!("{key}={value}");
        if let Ok(o) = Override::parse(&text) {
            let mut c = Config::load(&f).expect("loads");
            let _ = c.try_apply(&o);
            let _ = c.hash();
        }
    }
}
