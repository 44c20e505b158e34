//! The paper's grids (Tables 1–3) at a tiny budget: retarget → train → evaluate → report.

#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may panic

use std::path::{Path, PathBuf};

use interplay_experiment::train::TrainRunner;
use interplay_experiment::{GridOptions, load_grid, run_grid};
use interplay_report::write_report;

fn grid_file(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../experiments/grids/{name}.yaml"))
}

/// Overrides that shrink every cell to one iteration of a few steps on one short clip.
fn tiny(out: &Path) -> Vec<String> {
    let list = serde_json::to_string(&tiny_set(out)).unwrap();
    vec!["seeds=[0]".into(), format!("set={list}")]
}

/// The grid `set` items of [`tiny`].
fn tiny_set(out: &Path) -> Vec<String> {
    vec![
        format!("run.output_dir={}", out.display()),
        format!("retarget.cache_dir={}", out.join("cache").display()),
        "run.iterations=1".into(),
        "run.n_envs=1".into(),
        "run.eval_episodes=1".into(),
        "run.eval_video=false".into(),
        "run.threads=1".into(),
        "learner.ppo.n_steps=4".into(),
        "learner.ppo.n_epochs=1".into(),
        "learner.ppo.n_minibatches=1".into(),
        "learner.ppo.network.actor_hidden=[16]".into(),
        "learner.ppo.network.critic_hidden=[16]".into(),
        "env.episode_s=0.2".into(),
        "data.clips=[handshake_00]".into(),
        "data.max_frames=12".into(),
        "retarget.params.shape_fit.iterations=40".into(),
        "retarget.params.motion_fit.iterations=10".into(),
        "retarget.params.harmanoid.shape_fit.iterations=40".into(),
        "retarget.params.harmanoid.root_offset.iterations=10".into(),
        "retarget.params.harmanoid.refine.iterations=5".into(),
    ]
}

fn run_tiny(name: &str, rows: usize) {
    let out = tempfile::tempdir().unwrap();
    let grid = load_grid(&grid_file(name), &tiny(out.path())).unwrap();
    assert_eq!(grid.cells.len(), rows);
    let options = GridOptions {
        workers: 1,
        threads: 1,
        force: false,
    };
    let outcomes = run_grid(&grid, &TrainRunner, &options);
    for o in &outcomes {
        assert_eq!(o.status, "completed", "{}: {}", o.id, o.detail);
        assert!(o.detail["eval"]["success_rate"].is_number(), "{}", o.detail);
    }
    let summary = out.path().join(format!("{name}.grid.json"));
    let table = write_report(&summary, &grid.spec.report).unwrap();
    assert_eq!(table.rows.len(), rows);
    assert!(table.rows.iter().all(|r| r.cells[0].is_some()), "{table:?}");
    let md = std::fs::read_to_string(out.path().join(format!("{name}.report.md"))).unwrap();
    assert!(md.contains(&grid.spec.report.title), "{md}");
}

#[test]
fn table1_runs_to_a_report() {
    run_tiny("table1", 3);
}

#[test]
fn table2_runs_to_a_report() {
    run_tiny("table2", 3);
}

#[test]
fn table3_runs_to_a_report() {
    run_tiny("table3", 4);
}

/// The small-scale grids (docs/reproduction.md) share one scale, line for line, so their
/// shared rows are the same runs: table1-small's Harmanoid cells are table3-small's row 4, and
/// its HOVER cells are table2-small's Single PHC (same config hash, same run directory).
#[test]
fn the_small_table_grids_share_their_scale_and_their_common_runs() {
    let grids: Vec<_> = ["table1-small", "table2-small", "table3-small"]
        .iter()
        .map(|n| load_grid(&grid_file(n), &[]).unwrap())
        .collect();
    assert_eq!(grids[0].spec.set, grids[1].spec.set);
    assert_eq!(grids[0].spec.set, grids[2].spec.set);
    let hash = |g: usize, id: &str| {
        let cell = grids[g].cells.iter().find(|c| c.id == id).unwrap();
        let exp = grids[g].load_cell(cell).unwrap();
        (
            exp.config.hash(),
            interplay_experiment::run::run_dir(&exp, "seed0"),
        )
    };
    assert_eq!(hash(0, "harmanoid/seed0"), hash(2, "harmanoid/seed0"));
    assert_eq!(hash(0, "hover/seed0"), hash(1, "hover/seed0"));
    // Every category trains on its variant 00 and is tested on its variant 05.
    let cell = grids[0].load_cell(&grids[0].cells[0]).unwrap();
    let data = &cell.experiment.data;
    for cat in interplay_human::library::CATEGORIES {
        assert!(data.clips.contains(&format!("{cat}_00")), "{cat}");
        assert!(data.test_clips.contains(&format!("{cat}_05")), "{cat}");
    }
    assert_eq!((data.clips.len(), data.test_clips.len()), (8, 8));
}

#[test]
fn table1_small_runs_to_a_report_with_held_out_columns() {
    let out = tempfile::tempdir().unwrap();
    let name = "table1-small";
    let file = grid_file(name);
    let own = load_grid(&file, &[]).unwrap().spec.set;
    // The grid's own list, then the tiny budget; a held-out clip of another category.
    let mut set: Vec<String> = own;
    set.extend(tiny_set(out.path()));
    set.push("data.test_clips=[hug_05]".into());
    let list = serde_json::to_string(&set).unwrap();
    let grid = load_grid(&file, &["seeds=[0]".into(), format!("set={list}")]).unwrap();
    let outcomes = run_grid(
        &grid,
        &TrainRunner,
        &GridOptions {
            workers: 1,
            threads: 1,
            force: false,
        },
    );
    for o in &outcomes {
        assert_eq!(o.status, "completed", "{}: {}", o.id, o.detail);
        assert_eq!(o.detail["test"]["episodes"], 1, "{}", o.detail);
    }
    let table = write_report(
        &out.path().join(format!("{name}.grid.json")),
        &grid.spec.report,
    )
    .unwrap();
    let test_col = table
        .columns
        .iter()
        .position(|(key, _)| key == "test.success_rate")
        .unwrap();
    assert!(
        table.rows.iter().all(|r| r.cells[test_col].is_some()),
        "{table:?}"
    );
}

/// table1-medium.yaml is table1-small.yaml trained longer: its cells differ from the small
/// ones only in keys a resume may change, so a small run copied under the medium output
/// directory continues there (docs/reproduction.md).
#[test]
fn the_medium_table1_grid_differs_from_the_small_one_only_in_resume_free_keys() {
    let small = load_grid(&grid_file("table1-small"), &[]).unwrap();
    let medium = load_grid(&grid_file("table1-medium"), &[]).unwrap();
    assert_eq!(small.cells.len(), medium.cells.len());
    for (s, m) in small.cells.iter().zip(&medium.cells) {
        assert_eq!(s.id, m.id);
        let (s, m) = (small.load_cell(s).unwrap(), medium.load_cell(m).unwrap());
        let changed = changed_keys(s.config.value(), m.config.value());
        assert_eq!(changed, vec!["run.iterations", "run.output_dir"]);
        assert!(
            changed
                .iter()
                .all(|k| interplay_experiment::run::RESUME_FREE_KEYS.contains(&k.as_str()))
        );
        assert_eq!(
            (s.experiment.run.iterations, m.experiment.run.iterations),
            (400, 1000)
        );
    }
}

#[test]
fn the_curriculum_ramp_grid_is_table1s_harmanoid_cell_with_only_the_ramp_changed() {
    let table1 = load_grid(&grid_file("table1-small"), &[]).unwrap();
    let ramp = load_grid(&grid_file("curriculum-ramp-small"), &[]).unwrap();
    // Seeds 0-2 are Table 1's Harmanoid cells; the ramp grid adds seeds 3 and 4.
    let ids: Vec<&str> = ramp.cells.iter().map(|c| c.id.as_str()).collect();
    assert_eq!(
        ids,
        (0..5)
            .map(|s| format!("harmanoid/seed{s}"))
            .collect::<Vec<_>>()
    );
    let harmanoid: Vec<_> = table1
        .cells
        .iter()
        .filter(|c| c.id.starts_with("harmanoid/"))
        .collect();
    assert_eq!(harmanoid.len(), 3);
    for (t, r) in harmanoid.into_iter().zip(&ramp.cells) {
        assert_eq!(t.id, r.id);
        let (t, r) = (table1.load_cell(t).unwrap(), ramp.load_cell(r).unwrap());
        let changed = changed_keys(t.config.value(), r.config.value());
        assert_eq!(
            changed,
            vec![
                "env.curriculum.min_tracking_scale",
                "env.curriculum.proficiency",
                "env.rewards.contact.weight",
                "env.rewards.contact_penalty.weight",
                "env.rewards.interaction.weight",
                "run.output_dir",
            ]
        );
        // A quarter of the preset's weights, grown back to them by the curriculum's clamp.
        let (te, re) = (&t.experiment.env, &r.experiment.env);
        let scale = re.curriculum.max_interaction_scale;
        assert_eq!(scale, 4.0);
        for term in ["interaction", "contact", "contact_penalty"] {
            let (preset, ramped) = (&te.rewards[term], &re.rewards[term]);
            let (preset, ramped) = (preset.as_ref().unwrap(), ramped.as_ref().unwrap());
            assert_eq!(ramped.weight * scale, preset.weight, "{term}");
        }
    }
}

#[test]
fn the_curriculum_gate_grid_is_the_ramp_grid_with_only_the_gate_added() {
    for (r, g) in twins(
        "curriculum-ramp-small",
        "harmanoid/",
        "curriculum-gate-small",
    ) {
        let changed = changed_keys(r.config.value(), g.config.value());
        assert_eq!(
            changed,
            vec!["env.curriculum.max_fall_share", "run.output_dir"]
        );
        assert_eq!(g.experiment.env.curriculum.max_fall_share, Some(0.3));
    }
}

#[test]
fn the_solo_start_grid_is_table1s_harmanoid_cell_with_only_the_solo_phase_added() {
    for (t, s) in twins("table1-small", "harmanoid/", "solo-start-small") {
        let changed = changed_keys(t.config.value(), s.config.value());
        assert_eq!(
            changed,
            vec!["env.curriculum.solo_iterations", "run.output_dir"]
        );
        assert_eq!(s.experiment.env.curriculum.solo_iterations, Some(150));
        assert_eq!(s.experiment.run.iterations, 400);
    }
}

#[test]
fn the_phc_references_grid_is_table1s_harmanoid_cell_on_hovers_references() {
    let harmanoid = twins("table1-small", "harmanoid/", "harmanoid-phc-refs-small");
    let hover = five_seeds_of("table1-small", "hover/");
    for ((t, p), (_, h)) in harmanoid.iter().zip(&hover) {
        let changed = changed_keys(t.config.value(), p.config.value());
        assert_eq!(changed, vec!["retarget.method", "run.output_dir"]);
        // The references are HOVER's: the same retargeting section, so the same cache entry.
        assert_eq!(p.config.value()["retarget"], h.config.value()["retarget"]);
    }
}

#[test]
fn the_hover_collisions_grid_is_table1s_hover_cell_with_the_robots_colliding() {
    for (t, c) in twins("table1-small", "hover/", "hover-collisions-small") {
        let changed = changed_keys(t.config.value(), c.config.value());
        assert_eq!(changed, vec!["env.sim.robot_collision", "run.output_dir"]);
        assert!(!t.experiment.env.sim.robot_collision);
        assert!(c.experiment.env.sim.robot_collision);
    }
}

#[test]
fn the_bounded_obs_grid_is_table1s_harmanoid_cell_with_the_masks_scaled_by_their_bounds() {
    for (t, b) in twins("table1-small", "harmanoid/", "bounded-obs-small") {
        let changed = changed_keys(t.config.value(), b.config.value());
        assert_eq!(changed, vec!["learner.ppo.bounded_obs", "run.output_dir"]);
        assert_eq!(b.config.value()["learner"]["ppo"]["bounded_obs"], "bounds");
    }
}

#[test]
fn the_vanilla_proprio_grid_is_table3s_vanilla_row_with_hovers_observations() {
    let pairs = twins("table3-small", "vanilla/", "vanilla-proprio-small");
    let hover = five_seeds_of("table1-small", "hover/");
    for ((v, p), (_, h)) in pairs.iter().zip(&hover) {
        assert_eq!(p.experiment.run.seeds, v.experiment.run.seeds);
        let changed = changed_keys(v.config.value(), p.config.value());
        let mut want = vec!["description", "name"];
        want.extend(OBSERVATION_LISTS_AND_OUTPUT);
        want.sort();
        assert_eq!(changed, want);
        // The observations are HOVER's.
        assert_eq!(observations(p), observations(h));
    }
}

#[test]
fn the_no_masks_grid_is_table3s_vanilla_row_without_the_three_masks() {
    let masks = ["ref_contact_self", "ref_contact_partner", "contact_state"];
    for (v, n) in twins("table3-small", "vanilla/", "vanilla-no-masks-small") {
        let changed = changed_keys(v.config.value(), n.config.value());
        assert_eq!(changed, OBSERVATION_LISTS_AND_OUTPUT);
        // Each list is the vanilla row's with the masks taken out, order kept.
        for group in ["policy", "critic"] {
            let kept: Vec<_> = (observations(&v)[group].as_array().unwrap().iter())
                .filter(|t| !masks.iter().any(|m| t.as_str() == Some(m)))
                .cloned()
                .collect();
            assert_eq!(
                observations(&n)[group].as_array().unwrap(),
                &kept,
                "{group}"
            );
        }
    }
}

#[test]
fn the_harmanoid_no_masks_grid_has_the_vanilla_no_masks_observations() {
    let no_masks = twins("table3-small", "vanilla/", "vanilla-no-masks-small");
    let pairs = twins("table1-small", "harmanoid/", "harmanoid-no-masks-small");
    for ((t, h), (_, n)) in pairs.iter().zip(&no_masks) {
        let changed = changed_keys(t.config.value(), h.config.value());
        assert_eq!(changed, OBSERVATION_LISTS_AND_OUTPUT);
        assert_eq!(observations(h), observations(n));
    }
}

#[test]
fn the_contact_split_grids_are_table1s_harmanoid_cell_without_one_contact_term() {
    for (grid, dropped, kept) in [
        ("harmanoid-no-penalty-small", "contact_penalty", "contact"),
        (
            "harmanoid-no-contact-reward-small",
            "contact",
            "contact_penalty",
        ),
    ] {
        for (t, g) in twins("table1-small", "harmanoid/", grid) {
            let changed = changed_keys(t.config.value(), g.config.value());
            assert_eq!(
                changed,
                [format!("env.rewards.{dropped}"), "run.output_dir".into()]
            );
            // A null in the config drops the term from the resolved set.
            let rewards = &g.experiment.env.rewards;
            assert!(rewards.get(dropped).is_none_or(Option::is_none), "{grid}");
            assert!(t.experiment.env.rewards[dropped].is_some(), "{grid}");
            assert_eq!(
                rewards[kept], t.experiment.env.rewards[kept],
                "{grid}: {kept}"
            );
        }
    }
}

/// What the observation grids change in their twin's config, sorted.
const OBSERVATION_LISTS_AND_OUTPUT: [&str; 3] = [
    "env.observations.critic",
    "env.observations.policy",
    "run.output_dir",
];

/// A resolved config's `env.observations` section.
fn observations(l: &Loaded) -> serde_json::Value {
    l.config.value()["env"]["observations"].clone()
}

type Loaded = interplay_experiment::LoadedExperiment;

/// Every cell of grid `other` (5 seeds) beside its twin in grid `base`: the cell of the same
/// seed among `base`'s cells of method `prefix` (`other`'s method may have another name),
/// with `other`'s seeds.
fn twins(base: &str, prefix: &str, other: &str) -> Vec<(Loaded, Loaded)> {
    let other = load_grid(&grid_file(other), &[]).unwrap();
    let base = five_seeds_of(base, prefix);
    assert_eq!(other.cells.len(), base.len());
    let seed = |id: &str| id.rsplit_once('/').map(|(_, s)| s.to_owned());
    (base.into_iter().zip(&other.cells))
        .map(|((id, b), o)| {
            assert_eq!(seed(&id), seed(&o.id), "{id} beside {}", o.id);
            (b, other.load_cell(o).unwrap())
        })
        .collect()
}

/// The cells of grid `grid` whose id starts with `prefix`, with seeds 0-4, loaded in order
/// with their ids.
fn five_seeds_of(grid: &str, prefix: &str) -> Vec<(String, Loaded)> {
    let grid = load_grid(&grid_file(grid), &["seeds=[0, 1, 2, 3, 4]".to_owned()]).unwrap();
    let cells: Vec<_> = (grid.cells.iter())
        .filter(|c| c.id.starts_with(prefix))
        .map(|c| (c.id.clone(), grid.load_cell(c).unwrap()))
        .collect();
    assert_eq!(cells.len(), 5, "{prefix}");
    cells
}

/// The key paths whose values differ between two resolved configs, sorted.
fn changed_keys(a: &serde_json::Value, b: &serde_json::Value) -> Vec<String> {
    let mut changed = Vec::new();
    diff("", a, b, &mut changed);
    changed
}

fn diff(prefix: &str, a: &serde_json::Value, b: &serde_json::Value, out: &mut Vec<String>) {
    match (a, b) {
        (serde_json::Value::Object(x), serde_json::Value::Object(y)) => {
            let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
            keys.sort();
            keys.dedup();
            let null = serde_json::Value::Null;
            for k in keys {
                let path = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                diff(
                    &path,
                    x.get(k).unwrap_or(&null),
                    y.get(k).unwrap_or(&null),
                    out,
                );
            }
        }
        _ if a != b => out.push(prefix.to_owned()),
        _ => {}
    }
}

/// table1-hug.yaml is Table 1's Harmanoid and HOVER cells, seed by seed, on the hug
/// category: the benchmark task Hug-H1-v1's train clips, its test split held out, trained
/// longer. Nothing else of a row's recipe changes.
#[test]
fn the_hug_grid_is_table1s_harmanoid_and_hover_cells_on_hug_h1_v1s_clips() {
    let task = interplay_experiment::load(&grid_file("../tasks/Hug-H1-v1"), &[]).unwrap();
    let task_clips = &task.config.value()["data"]["clips"];
    assert_eq!(task_clips.as_array().map(Vec::len), Some(5), "{task_clips}");
    for prefix in ["harmanoid/", "hover/"] {
        let small = five_seeds_of("table1-small", prefix);
        let hug = five_seeds_of("table1-hug", prefix);
        for ((id, t), (hug_id, h)) in small.into_iter().zip(hug) {
            assert_eq!(id, hug_id);
            let changed = changed_keys(t.config.value(), h.config.value());
            assert_eq!(
                changed,
                [
                    "data.clips",
                    "data.test_clips",
                    "run.eval_episodes",
                    "run.iterations",
                    "run.output_dir"
                ],
                "{id}"
            );
            let data = &h.config.value()["data"];
            assert_eq!(&data["clips"], task_clips, "{id}");
            // Hug-H1-v1's test split in the benchmark registry (crates/benchmark/src/task.rs).
            assert_eq!(
                data["test_clips"],
                serde_json::json!(["hug_05", "hug_06"]),
                "{id}"
            );
            // 2 episodes per training clip, as table1-small's 16 over its 8 clips.
            assert_eq!(h.experiment.run.eval_episodes, 10, "{id}");
            assert_eq!(h.experiment.run.iterations, 800, "{id}");
        }
    }
}
