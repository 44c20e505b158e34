//! experiments/*.yaml: base.yaml equals the Rust defaults; every preset loads and validates;
//! the paper's grids expand to the expected cells.

#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may panic

use std::path::{Path, PathBuf};

use interplay_experiment::{DataSection, RetargetSection, RunSection, load, load_grid};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn experiments() -> PathBuf {
    root().join("experiments")
}

#[test]
fn base_yaml_is_exactly_the_rust_defaults() {
    let loaded = load(&experiments().join("base.yaml"), &[]).unwrap();
    let exp = &loaded.experiment;
    assert_eq!(exp.robot, Default::default());
    assert_eq!(exp.data, DataSection::default());
    // The keypoint sets base.yaml leaves null are the robot's, filled in at load.
    let mut env = interplay_envs::EnvConfig::default();
    env.bodies = env.bodies.filled_from(&loaded.resolved.robots[0]).unwrap();
    assert!(env.bodies.tracked.as_ref().is_some_and(|t| t.len() == 23));
    assert_eq!(exp.env, env);
    assert_eq!(
        exp.learner.ppo,
        interplay_algos::config::PpoConfig::default()
    );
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

/// Every experiment file under experiments/ except the embedded benchmark tasks.
fn experiment_files() -> Vec<PathBuf> {
    let mut out = vec![
        experiments().join("quickstart.yaml"),
        experiments().join("scripted.yaml"),
    ];
    for dir in ["presets", "ablations", "baselines", "retarget", "robots"] {
        for e in std::fs::read_dir(experiments().join(dir))
            .unwrap()
            .flatten()
        {
            out.push(e.path());
        }
    }
    out.sort();
    out
}

#[test]
fn every_preset_loads_and_builds_its_env() {
    let files = experiment_files();
    assert!(files.len() >= 11, "{files:?}");
    for f in files {
        let exp = load(&f, &[]).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        exp.experiment.env.validate().unwrap();
        let robots = exp.resolved.robots_for(2).unwrap();
        // The env checks observation terms, reward terms and body sets against each robot;
        // scripted references keep this cheap (the data section is checked by its own tests).
        let refs = interplay_envs::scripted::library_of(&robots).unwrap();
        let mut env_exp = exp.clone();
        env_exp.experiment.env.clips = interplay_envs::ClipSelection::All;
        interplay_experiment::data::env_on(&env_exp, &refs, 1, false)
            .unwrap_or_else(|e| panic!("{}: {e}", f.display()));
    }
}

#[test]
fn the_env_keypoint_sets_are_the_robots_unless_one_is_given() {
    let file = experiments().join("robots/g1-handshake.yaml");
    let g1 = load(&file, &[]).unwrap();
    let robot = &g1.resolved.robots[0];
    let sets = robot.config.body_sets.clone().unwrap();
    let bodies = &g1.experiment.env.bodies;
    assert_eq!(bodies.tracked.as_ref(), Some(&sets.tracked));
    assert_eq!(bodies.tracked.as_ref().map(Vec::len), Some(33));
    assert_eq!(bodies.interaction.as_ref(), Some(&sets.interaction));
    // One set given: that one is the user's, the others stay the robot's.
    let one = load(
        &file,
        &["env.bodies.vr=[left_hand_link, right_hand_link]".into()],
    )
    .unwrap();
    let bodies = &one.experiment.env.bodies;
    assert_eq!(bodies.vr.as_deref().map(<[String]>::len), Some(2));
    assert_eq!(bodies.lower.as_ref(), Some(&sets.lower));
    // An H1 set on a G1 names the key and the missing keypoint when the env is built.
    let h1_lower = "env.bodies.lower=[pelvis, left_ankle_link]";
    let bad = load(&file, &[h1_lower.into()]).unwrap();
    let refs = interplay_envs::scripted::library(robot).unwrap();
    let err = interplay_experiment::data::env_on(&bad, &refs, 1, false)
        .err()
        .expect("an H1 link on a G1")
        .to_string();
    assert!(
        err.contains("bodies.lower[1]") && err.contains("left_ankle_link"),
        "{err}"
    );
}

fn rewards(file: &str) -> Vec<String> {
    let exp = load(&experiments().join(file), &[]).unwrap().experiment;
    exp.env
        .rewards
        .into_iter()
        .filter(|(_, v)| v.is_some())
        .map(|(k, _)| k)
        .collect()
}

#[test]
fn ablations_differ_from_harmanoid_only_in_their_rows_terms() {
    let full = rewards("presets/harmanoid.yaml");
    let without = |drop: &[&str]| -> Vec<String> {
        full.iter()
            .filter(|k| !drop.contains(&k.as_str()))
            .cloned()
            .collect()
    };
    assert!(full.contains(&"interaction".to_string()) && full.contains(&"contact".to_string()));
    assert_eq!(
        rewards("ablations/vanilla.yaml"),
        without(&["interaction", "contact", "contact_penalty"])
    );
    assert_eq!(
        rewards("ablations/interaction_reward.yaml"),
        without(&["contact", "contact_penalty"])
    );
    assert_eq!(
        rewards("ablations/contact_reward.yaml"),
        without(&["interaction"])
    );
    let curriculum = |f: &str| {
        load(&experiments().join(f), &[])
            .unwrap()
            .experiment
            .env
            .curriculum
            .enabled
    };
    assert!(curriculum("presets/harmanoid.yaml"));
    for f in ["vanilla", "interaction_reward", "contact_reward"] {
        assert!(!curriculum(&format!("ablations/{f}.yaml")), "{f}");
    }
}

#[test]
fn baselines_see_no_partner_and_train_without_robot_collisions() {
    use interplay_retarget::Method;
    for (file, method) in [
        ("baselines/exbody.yaml", Method::DIRECT_COPY),
        ("baselines/hover.yaml", Method::PHC),
        ("retarget/phc.yaml", Method::PHC),
        ("retarget/phc_ic.yaml", Method::PHC_IC),
        ("retarget/harmanoid.yaml", Method::HARMANOID),
    ] {
        let exp = load(&experiments().join(file), &[]).unwrap().experiment;
        assert_eq!(exp.retarget.method, method, "{file}");
        assert!(!exp.env.sim.robot_collision, "{file}");
        let text = format!("{:?}", exp.env.observations);
        for partner in [
            "partner_summary",
            "ref_contact_partner",
            "contact_state",
            "contact_force_mag",
        ] {
            assert!(!text.contains(partner), "{file} observes {partner}");
        }
        let r = rewards(file);
        assert!(
            !r.iter()
                .any(|k| k.starts_with("interaction") || k.starts_with("contact")),
            "{file}: {r:?}"
        );
    }
}

#[test]
fn table3_dry_run_lists_rows_times_seeds() {
    let grid = load_grid(&experiments().join("grids/table3.yaml"), &[]).unwrap();
    let ids: Vec<&str> = grid.cells.iter().map(|c| c.id.as_str()).collect();
    let mut expected = Vec::new();
    for name in [
        "vanilla",
        "interaction_reward",
        "contact_reward",
        "harmanoid",
    ] {
        for seed in 0..3 {
            expected.push(format!("{name}/seed{seed}"));
        }
    }
    assert_eq!(ids, expected);
    for g in ["table1", "table2", "critic_sweep"] {
        let grid = load_grid(&experiments().join(format!("grids/{g}.yaml")), &[]).unwrap();
        assert_eq!(
            grid.cells.len(),
            if g == "table1" || g == "table2" { 9 } else { 6 },
            "{g}"
        );
        for cell in &grid.cells {
            grid.load_cell(cell).unwrap();
        }
    }
    let sweep = load_grid(&experiments().join("grids/critic_sweep.yaml"), &[]).unwrap();
    assert_eq!(
        sweep.cells[3].id,
        "harmanoid/critic_input=centralized__seed0"
    );
}

#[test]
fn robot_joints_change_gains_and_name_the_key_and_line_when_wrong() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("gains.yaml");
    std::fs::write(
        &file,
        "name: gains\nrobot:\n  joints:\n    left_ankle_joint: {kp: 40.0, kd: 2.0}\n    right_knee_joint: {default_pos: 0.3}\n",
    )
    .unwrap();
    let robot = load(&file, &[]).unwrap().resolved.robots[0].clone();
    let h1 = interplay_robot::Robot::h1();
    let ankle = &robot.config.joints["left_ankle_joint"];
    assert_eq!((ankle.kp, ankle.kd), (40.0, 2.0));
    let knee = &robot.config.joints["right_knee_joint"];
    let h1_knee = &h1.config.joints["right_knee_joint"];
    assert_eq!(
        (knee.default_pos, knee.kp),
        (0.3, h1_knee.kp),
        "only the keys given change"
    );
    let k = robot.model.dof_index("right_knee_joint").unwrap();
    assert_eq!(
        robot.default_q()[k],
        0.3,
        "the resolved default pose follows"
    );
    assert_eq!(
        robot.config.joints["right_ankle_joint"],
        h1.config.joints["right_ankle_joint"]
    );

    std::fs::write(
        &file,
        "name: gains\nrobot:\n  joints:\n    left_ankle_jont: {kp: 40.0}\n",
    )
    .unwrap();
    // Loading checks the robot, so a bad joint is an error of the file itself.
    let err = load(&file, &[]).unwrap_err().to_string();
    assert!(err.contains("gains.yaml:4"), "{err}");
    assert!(err.contains("robot.joints.left_ankle_jont"), "{err}");
    assert!(err.contains("no actuated joint"), "{err}");
    std::fs::write(
        &file,
        "name: gains\nrobot:\n  joints:\n    left_ankle_joint: {kp: -1.0}\n",
    )
    .unwrap();
    let err = load(&file, &[]).unwrap_err().to_string();
    assert!(err.contains("kp must be finite and >= 0"), "{err}");
    std::fs::write(
        &file,
        "name: gains\nrobot:\n  joints:\n    left_ankle_joint: {kq: 1.0}\n",
    )
    .unwrap();
    assert!(load(&file, &[]).is_err(), "unknown keys are errors");
}

#[test]
fn a_mixed_pair_names_one_robot_per_agent() {
    let file = experiments().join("robots/h1g1-handshake.yaml");
    let exp = load(&file, &[]).unwrap();
    let names: Vec<&str> = exp
        .resolved
        .robots
        .iter()
        .map(|r| r.config.name.as_str())
        .collect();
    assert_eq!(names, ["h1", "g1"]);
    assert!(exp.resolved.shared_robot().is_none());
    // The H1 entry's ankle gains apply to the H1 only.
    let h1 = &exp.resolved.robots[0];
    let ankle = h1.model.dof_index("left_ankle_joint").unwrap();
    assert_eq!(h1.resolved().kp[ankle], 80.0);
    // The agents' keypoint sets come from their own robots when the env is built.
    assert_eq!(exp.experiment.env.bodies.tracked, None);
    // One robot for two agents, or one per agent: three is an error at `robots`.
    let err = exp.resolved.robots_for(3).err().unwrap().to_string();
    assert!(err.contains("robots") && err.contains("2 robots"), "{err}");
}

#[test]
fn robots_errors_name_the_entry_and_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("mixed.yaml");
    let base = experiments().join("base.yaml");
    let write = |body: &str| {
        std::fs::write(
            &file,
            format!("extends: {}\nname: mixed\n{body}", base.display()),
        )
        .unwrap()
    };
    write("robots:\n  - h1\n  - name: nope\n");
    let err = load(&file, &[]).err().unwrap().to_string();
    assert!(
        err.contains("mixed.yaml:5") && err.contains("robots.1.name"),
        "{err}"
    );
    write("robot:\n  joints: {left_ankle_joint: {kp: 80.0}}\nrobots: [h1, g1]\n");
    let err = load(&file, &[]).err().unwrap().to_string();
    assert!(
        err.contains("robots") && err.contains("robot.joints"),
        "{err}"
    );
    write("robots:\n  - h1\n  - {name: g1, joints: {left_ankle_joint: {kp: 80.0}}}\n");
    let err = load(&file, &[]).err().unwrap().to_string();
    assert!(err.contains("robots.1.joints.left_ankle_joint"), "{err}");
    // A single name is every agent's robot, like `robot.name`.
    write("robots: g1\n");
    let one = load(&file, &[]).unwrap();
    assert_eq!(one.resolved.robots.len(), 1);
    assert_eq!(one.resolved.shared_robot().unwrap().config.name, "g1");
    assert_eq!(one.resolved.robots_for(2).unwrap().len(), 2);
}
