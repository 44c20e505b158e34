//! A reward function and an observation term defined outside the crate, registered at run
//! time, selected by name in the env config exactly like the built-in ones (`docs/extending.md`).

use std::collections::BTreeMap;

use interplay_core::env::{StepOutput, VecMultiAgentEnv};
use interplay_envs::bodies::BodySets;
use interplay_envs::context::StepContext;
use interplay_envs::obs::{ObsContext, ObsTermSpec, ObservationTerm, register_observation_term};
use interplay_envs::rewards::{
    RegistryEntry, RewardGroup, RewardTerm, RewardTermSpec, parse_params, register_reward_function,
};
use interplay_envs::scripted::library;
use interplay_envs::{EnvConfig, EnvsError, InteractionEnv};
use interplay_robot::Robot;
use serde::Deserialize;
use serde_json::json;

/// A reward that pays `value` to every agent on every step.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Constant {
    value: f64,
}

impl RewardTerm for Constant {
    fn compute(&self, _ctx: &StepContext<'_>, out: &mut [f64]) {
        out.fill(self.value);
    }
}

fn register() {
    register_reward_function(RegistryEntry {
        name: "test_constant",
        default_group: RewardGroup::Regularization,
        build: |params| Ok(Box::new(parse_params::<Constant>(params)?)),
    });
    register_observation_term("test_partner_distance", PartnerDistance);
}

/// One reward term `bonus`.
fn bonus(function: &str, weight: f64, params: serde_json::Value) -> EnvConfig {
    config(BTreeMap::from([(
        "bonus".to_owned(),
        Some(RewardTermSpec::new(function, weight, params)),
    )]))
}

/// The distance from my root to the partner's first interaction keypoint (m).
#[derive(Debug)]
struct PartnerDistance;

impl ObservationTerm for PartnerDistance {
    fn dim(&self, _agent: usize, _sets: &[BodySets]) -> usize {
        1
    }
    fn write(&self, c: &ObsContext<'_>, out: &mut Vec<f32>) {
        let Some(partner) = c.partners().next() else {
            out.push(0.0);
            return;
        };
        let keypoint = partner.sim.keypoints[partner.sets.interaction[0]];
        let root = c.me.sim.root().translation.vector;
        out.push((keypoint - root).norm() as f32);
    }
}

fn config(rewards: BTreeMap<String, Option<RewardTermSpec>>) -> EnvConfig {
    let mut cfg = EnvConfig {
        episode_s: 0.5,
        rewards,
        ..EnvConfig::default()
    };
    cfg.curriculum.enabled = false;
    cfg.observations.policy = vec![
        ObsTermSpec::Name("test_partner_distance".into()),
        ObsTermSpec::Name("partner_summary".into()),
    ];
    cfg
}

fn build(cfg: &EnvConfig) -> Result<InteractionEnv, EnvsError> {
    let robot = Robot::h1();
    let lib = library(&robot).expect("scripted library");
    InteractionEnv::new(cfg, &robot, &lib, 2)
}

fn build_error(cfg: &EnvConfig) -> String {
    match build(cfg) {
        Ok(_) => panic!("the env should not build"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn terms_from_outside_the_crate_are_selected_by_name() {
    register();
    let mut env = build(&bonus("test_constant", 0.5, json!({"value": 3.0}))).expect("env builds");
    let table = env.reward_table();
    assert_eq!(table.len(), 1);
    assert_eq!(
        (table[0].1, table[0].3),
        ("test_constant", RewardGroup::Regularization)
    );
    let layout = env.observation_layout(0);
    assert_eq!(layout.policy[0], ("test_partner_distance", 1));

    let spec = env.spec().clone();
    let mut out = StepOutput::new(&spec);
    env.reset(7, &mut out).expect("reset");
    let zeros = vec![0.0f32; spec.n_envs * 2 * spec.act_dim()];
    for _ in 0..5 {
        env.step(&zeros, &mut out).expect("step");
        // weight × value, unscaled (regularization group, no dt scaling).
        assert!(out.rewards.iter().all(|&r| r == 1.5), "{:?}", out.rewards);
        // The distance equals the norm of partner_summary's first vector (the same point in
        // my heading frame): an independent path through the built-in term.
        for row in out.policy_obs.chunks(spec.policy_dim()) {
            let summary = &row[1..4];
            let norm = summary.iter().map(|v| v * v).sum::<f32>().sqrt();
            assert!((row[0] - norm).abs() < 1e-5 * norm.max(1.0), "{row:?}");
            assert!(row[0] > 0.1, "the robots stand apart");
        }
    }
}

#[test]
fn an_outside_term_checks_its_parameters_like_a_built_in_one() {
    register();
    let text = build_error(&bonus("test_constant", 1.0, json!({"valeu": 3.0})));
    assert!(
        text.contains("rewards.bonus") && text.contains("valeu"),
        "{text}"
    );

    let text = build_error(&bonus("no_such_function", 1.0, json!({})));
    assert!(
        text.contains("no_such_function") && text.contains("test_constant"),
        "the known list names the registered function: {text}"
    );
}

/// A term that declares bounds: `(low, high)` as given, checked when the env builds.
#[derive(Debug)]
struct Flag(f32, f32);

impl ObservationTerm for Flag {
    fn dim(&self, _agent: usize, _sets: &[BodySets]) -> usize {
        2
    }
    fn write(&self, _c: &ObsContext<'_>, out: &mut Vec<f32>) {
        out.extend([self.0, self.1]);
    }
    fn bounds(&self) -> Option<(f32, f32)> {
        Some((self.0, self.1))
    }
}

#[test]
fn an_outside_term_reports_its_bounds_and_inverted_ones_are_errors() {
    register_observation_term("test_flag", Flag(0.0, 1.0));
    register_observation_term("test_inverted_flag", Flag(1.0, 0.0));
    let mut cfg = config(BTreeMap::new());
    cfg.observations.policy = vec![
        ObsTermSpec::Name("test_partner_distance".into()),
        ObsTermSpec::WithNoise {
            term: "test_flag".into(),
            noise: 0.5,
        },
    ];
    let env = build(&cfg).expect("env builds");
    let space = &env.spec().policy_obs_space;
    assert_eq!(space.low(), [f32::NEG_INFINITY, -0.5, -0.5]);
    assert_eq!(space.high(), [f32::INFINITY, 1.5, 1.5]);

    cfg.observations.policy[1] = ObsTermSpec::Name("test_inverted_flag".into());
    let text = build_error(&cfg);
    assert!(
        text.contains("observations.policy[1]") && text.contains("test_inverted_flag"),
        "{text}"
    );
}
