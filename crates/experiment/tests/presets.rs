//! experiments/*.yaml: base.yaml equals the Rust defaults; every preset loads and validates;
//! the paper's grids expand to the expected cells.

#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may panic

use std::path::{Path, PathBuf};

use interplay_experiment::{DataSection, RetargetSection, RunSection, load};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn experiments() -> PathBuf {
    root().join("experiments")
}

#[test]
fn base_yaml_is_exactly_the_rust_defaults() {
    let exp = load(&experiments().join("base.yaml"), &[])
        .unwrap()
        .experiment;
    assert_eq!(exp.robot, Default::default());
    assert_eq!(exp.data, DataSection::default());
    assert_eq!(exp.env, interplay_envs::EnvConfig::default());
    assert_eq!(exp.algo, interplay_algos::config::PpoConfig::default());
    // Paths are anchored to the repository's runs/ folder; everything else is the default.
    let expected = RetargetSection {
        cache_dir: Some("../runs/retarget-cache".into()),
        ..Default::default()
    };
    assert_eq!(exp.retarget, expected);
    let expected = RunSection {
        output_dir: "../runs".into(),
        ..Default::default()
    };
    assert_eq!(exp.run, expected);
}
