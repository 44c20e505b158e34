//! A few PPO iterations (local critic and MAPPO's centralized one) on a scripted scene of
//! three robots: the learner is sized from the env's spec, every robot's rewards and
//! observations reach it, and the three robots move under the policy's actions.

use std::path::Path;

use interplay_core::env::{StepOutput, VecMultiAgentEnv};
use interplay_envs::ReferencePair;
use interplay_envs::scripted::{ScriptOptions, scripted_pair};
use interplay_experiment::LoadedExperiment;
use interplay_experiment::data::env_on;
use interplay_experiment::train::new_learner;

fn experiment(critic: &str) -> LoadedExperiment {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../experiments/scripted.yaml");
    let overrides: Vec<String> = [
        "env.clips.clip=reach_three",
        "env.reset.sampling=start",
        "learner.ppo.n_steps=8",
        "learner.ppo.n_epochs=2",
        "learner.ppo.n_minibatches=2",
        "learner.ppo.network.actor_hidden=[32, 32]",
        "learner.ppo.network.critic_hidden=[32, 32]",
        &format!("learner.ppo.network.critic_input={critic}"),
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    interplay_experiment::load(&path, &overrides).expect("scripted experiment")
}

/// Three robots on a circle 1.2 m across, reaching towards its centre.
fn three_robot_library(exp: &LoadedExperiment) -> Vec<ReferencePair> {
    let options = ScriptOptions {
        name: "reach_three".into(),
        distance: 1.2,
        agents: 3,
        ..ScriptOptions::reach_hands()
    };
    vec![scripted_pair(&exp.resolved.robots[0], &options).expect("three-robot clip")]
}

#[test]
fn ppo_trains_on_a_three_robot_scene() {
    for critic in ["local", "centralized"] {
        let exp = experiment(critic);
        let lib = three_robot_library(&exp);
        let n_envs = 2;
        let mut env = env_on(&exp, &lib, n_envs, false).expect("env");
        let spec = env.spec().clone();
        assert_eq!(spec.n_agents(), 3);
        let layout = env.observation_layout(0);
        let per_agent_state: usize = layout.state.iter().map(|(_, d)| d).sum();
        assert_eq!(spec.state_dim(), 3 * per_agent_state);

        // Deterministic actions for the same observations before and after training.
        let mut probe = env_on(&exp, &lib, n_envs, false).expect("probe env");
        let mut probe_out = StepOutput::new(&spec);
        probe.reset(11, &mut probe_out).expect("reset");
        let mut learner = new_learner(&exp, &spec, 0).expect("learner");
        let before = learner
            .act_deterministic(&probe_out.policy_obs)
            .expect("act");
        assert_eq!(before.len(), n_envs * 3 * spec.act_dim());

        // Episodes start at the clip's first frame (`env.reset.sampling=start`).
        let start: Vec<Vec<f64>> = (0..3)
            .map(|a| env.track(0).expect("clip").frames[a][0].q.clone())
            .collect();
        let iterations = 3;
        for i in 0..iterations {
            let m = learner.train_iteration(&mut env).expect("iteration");
            for key in [
                "losses/policy_loss",
                "losses/value_loss",
                "losses/approx_kl",
                "losses/entropy",
            ] {
                let v = m.get(key).copied().unwrap_or(f64::NAN);
                assert!(v.is_finite(), "{critic}, iteration {i}: {key} = {v}");
            }
        }
        assert_eq!(learner.env_steps(), (iterations * 8 * n_envs) as u64);

        let after = learner
            .act_deterministic(&probe_out.policy_obs)
            .expect("act");
        assert!(after.iter().all(|a| a.is_finite()));
        // The shared actor was updated: every agent's deterministic actions changed.
        let j = spec.act_dim();
        for a in 0..3 {
            let row = |x: &[f32]| x[a * j..(a + 1) * j].to_vec();
            assert_ne!(row(&before), row(&after), "{critic}: agent {a}'s actions");
        }
        // Each of the three robots was driven: its joints left the reset pose.
        assert!(start.iter().all(|q| q.len() == j));
        for (a, q0) in start.iter().enumerate() {
            let q = &env.sim_frame(0, a).expect("frame").q;
            let moved = q
                .iter()
                .zip(q0)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
            assert!(
                moved > 1e-3,
                "{critic}: robot {a} moved at most {moved} rad"
            );
        }
    }
}
