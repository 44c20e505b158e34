//! A program that registers its own reward function and observation term, then hands the
//! command line to `interplay_cli::run_from`, trains an experiment YAML that names them; a
//! misspelt term name is a config error with the file and line (`docs/extending.md`).

use interplay_envs::bodies::BodySets;
use interplay_envs::context::StepContext;
use interplay_envs::obs::{ObsContext, ObservationTerm, register_observation_term};
use interplay_envs::rewards::{
    RegistryEntry, RewardGroup, RewardTerm, parse_params, register_reward_function,
};
use serde::Deserialize;

/// Pays `value` to each robot on every step it is alive.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct AliveBonus {
    value: f64,
}

impl RewardTerm for AliveBonus {
    fn compute(&self, ctx: &StepContext<'_>, out: &mut [f64]) {
        for (o, agent) in out.iter_mut().zip(ctx.agents) {
            *o = if agent.terminated { 0.0 } else { self.value };
        }
    }
}

/// The root's height above the ground (m).
#[derive(Debug)]
struct RootHeight;

impl ObservationTerm for RootHeight {
    fn dim(&self, _agent: usize, _sets: &[BodySets]) -> usize {
        1
    }
    fn write(&self, c: &ObsContext<'_>, out: &mut Vec<f32>) {
        out.push(c.me.sim.root().translation.z as f32);
    }
}

fn register() {
    register_reward_function(RegistryEntry {
        name: "test_alive_bonus",
        default_group: RewardGroup::Regularization,
        build: |params| Ok(Box::new(parse_params::<AliveBonus>(params)?)),
    });
    register_observation_term("test_root_height", RootHeight);
}

fn experiment(dir: &std::path::Path, policy_term: &str) -> String {
    let scripted = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../experiments/scripted.yaml")
        .display()
        .to_string();
    let path = dir.join(format!("{policy_term}.yaml"));
    let yaml = format!(
        "extends: {scripted}\n\
         env:\n  \
           episode_s: 0.2\n  \
           rewards:\n    \
             alive: {{fn: test_alive_bonus, weight: 2.0, value: 0.5}}\n  \
           observations:\n    \
             policy: [projected_gravity, {policy_term}, last_action]\n\
         run:\n  \
           output_dir: {out}\n  \
           iterations: 2\n  \
           n_envs: 2\n  \
           threads: 1\n  \
           eval_episodes: 1\n  \
           eval_video: false\n",
        out = dir.join("runs").display()
    );
    std::fs::write(&path, yaml).expect("write experiment");
    path.display().to_string()
}

#[test]
fn a_program_trains_with_its_own_reward_and_observation_terms() {
    register();
    let dir = tempfile::tempdir().expect("tmp");
    let yaml = experiment(dir.path(), "test_root_height");
    let args = ["interplay", "train", yaml.as_str()];
    assert_eq!(interplay_cli::run_from(args), 0);
    let run = std::fs::read_dir(dir.path().join("runs"))
        .expect("runs")
        .flatten()
        .next()
        .expect("a run directory")
        .path()
        .join("seed0");
    let rows = std::fs::read_to_string(run.join("metrics.jsonl")).expect("metrics");
    assert_eq!(rows.lines().count(), 2);
    let first: serde_json::Value =
        serde_json::from_str(rows.lines().next().expect("a row")).expect("json");
    let value = |key: &str| {
        first[key]
            .as_f64()
            .unwrap_or_else(|| panic!("{key} is logged: {first}"))
    };
    // 2.0 × 0.5 per step alive: the episode sum is the episode length when nobody fell.
    assert_eq!(value("env/episode/fell"), 0.0, "{first}");
    assert_eq!(
        value("env/episode_reward/alive"),
        value("charts/episodic_length")
    );
    let resolved = std::fs::read_to_string(run.join("config.resolved.yaml")).expect("resolved");
    assert!(resolved.contains("test_root_height"), "{resolved}");

    // A misspelt term is caught by `config check`, with the file and the line.
    let bad = experiment(dir.path(), "test_root_hieght");
    let code = interplay_cli::run_from(["interplay", "config", "check", bad.as_str()]);
    assert_eq!(code, 2, "an input error");
    let message = match interplay_experiment::load(std::path::Path::new(&bad), &[]) {
        Ok(exp) => exp.validate().expect_err("an unknown term").to_string(),
        Err(e) => e.to_string(),
    };
    assert!(
        message.contains("test_root_hieght.yaml:7") && message.contains("test_root_height"),
        "names the file, the line and the registered terms: {message}"
    );
}
