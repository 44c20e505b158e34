//! A scene of two different robots, an H1 (19 joints) and a G1 (29 joints): each agent has its
//! own spaces, rows are padded to the wider robot, partner terms read the partner's own body
//! sets, and each robot is simulated with its own model, gains and actions.

mod common;
use common::{dim_of, offset_of};

use approx::assert_relative_eq;
use interplay_core::env::{StepOutput, VecMultiAgentEnv};
use interplay_envs::config::ClipSelection;
use interplay_envs::sampling::PhaseSampling;
use interplay_envs::scripted::{ScriptOptions, library_of, scripted_scene};
use interplay_envs::{EnvConfig, EnvsError, InteractionEnv};
use interplay_robot::Robot;
use nalgebra::{UnitQuaternion, Vector3};

fn robots() -> Vec<Robot> {
    vec![Robot::h1(), Robot::builtin("g1").expect("built-in G1")]
}

/// Every episode starts at frame 0 with the exact reference joints.
fn cfg(clip: &str) -> EnvConfig {
    let mut cfg = EnvConfig {
        episode_s: 5.0,
        clips: ClipSelection::Clip(clip.into()),
        ..EnvConfig::default()
    };
    cfg.reset.sampling = PhaseSampling::Start;
    cfg.reset.joint_pos_noise = 0.0;
    cfg
}

fn env(clip: &str, n_envs: usize) -> InteractionEnv {
    let robots = robots();
    let lib = library_of(&[&robots[0], &robots[1]]).expect("scripted library");
    InteractionEnv::with_robots(&cfg(clip), &robots, &lib, n_envs).expect("mixed env")
}

#[test]
fn each_agent_has_its_robots_spaces_and_rows_are_padded_to_the_wider() {
    let robots = robots();
    let (h1, g1) = (&robots[0], &robots[1]);
    let env = env("reach_hands", 1);
    let spec = env.spec().clone();
    assert!(!spec.agents_alike());
    assert_eq!(env.robot(0).config.name, "h1");
    assert_eq!(env.robot(1).config.name, "g1");
    assert_eq!(spec.agents[0].action.flat_dim(), h1.model.dof());
    assert_eq!(spec.agents[1].action.flat_dim(), g1.model.dof());
    assert_eq!((h1.model.dof(), g1.model.dof()), (19, 29));
    assert_eq!(spec.act_dim(), 29);
    let (l0, l1) = (env.observation_layout(0), env.observation_layout(1));
    let sum = |g: &[(&str, usize)]| g.iter().map(|(_, d)| d).sum::<usize>();
    assert_eq!(spec.agents[0].policy_obs.flat_dim(), sum(&l0.policy));
    assert_eq!(spec.agents[1].policy_obs.flat_dim(), sum(&l1.policy));
    assert_eq!(spec.policy_dim(), sum(&l0.policy).max(sum(&l1.policy)));
    assert_eq!(spec.state_dim(), sum(&l0.state) + sum(&l1.state));
    // Own terms follow the own robot, partner terms the partner's robot.
    assert_eq!(dim_of(&l0.policy, "joint_pos_rel"), 19);
    assert_eq!(dim_of(&l1.policy, "joint_pos_rel"), 29);
    let links = |r: &Robot| r.model.links.len();
    assert_eq!(dim_of(&l0.policy, "ref_contact_self"), links(h1));
    assert_eq!(dim_of(&l0.policy, "ref_contact_partner"), links(g1));
    assert_eq!(dim_of(&l1.policy, "ref_contact_partner"), links(h1));
}

#[test]
fn padding_is_zero_and_partner_terms_read_the_partners_own_keypoints() {
    let mut env = env("reach_hands", 1);
    let spec = env.spec().clone();
    let mut out = StepOutput::new(&spec);
    env.reset(4, &mut out).expect("reset");
    let (pd, own) = (spec.policy_dim(), spec.agents[0].policy_obs.flat_dim());
    assert!(own < pd);
    let h1_row = &out.policy_obs[..pd];
    assert!(
        h1_row[own..].iter().all(|v| *v == 0.0),
        "H1 padding is zero"
    );
    assert!(h1_row[..own].iter().any(|v| *v != 0.0));

    // The H1's partner summary holds the G1's interaction keypoints (the G1's own indices)
    // relative to the H1's root, in the H1's heading frame.
    let layout = env.observation_layout(0);
    let at = offset_of(&layout.policy, "partner_summary");
    let g1 = env.robot(1).clone();
    let kps = g1.keypoints();
    let names = g1
        .config
        .body_sets
        .as_ref()
        .expect("sets")
        .interaction
        .clone();
    let me = *env.sim_frame(0, 0).expect("frame").root();
    let unyaw = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), -me.rotation.euler_angles().2);
    let partner = env.sim_frame(0, 1).expect("frame");
    for (i, name) in names.iter().enumerate() {
        let k = kps.index(name).expect("keypoint");
        let expected = unyaw * (partner.keypoints[k] - me.translation.vector);
        for (o, x) in h1_row[at + 3 * i..][..3].iter().zip(expected.iter()) {
            assert_relative_eq!(f64::from(*o), *x, epsilon = 1e-5);
        }
    }
}

#[test]
fn each_robot_takes_its_own_actions_and_ignores_the_padding() {
    // Env 0 and env 1 get the same actions except for garbage in the H1's padding; the G1
    // bends its left elbow (its own joint order) in both.
    let mut env = env("stand", 2);
    let spec = env.spec().clone();
    let w = spec.act_dim();
    let mut out = StepOutput::new(&spec);
    env.reset(9, &mut out).expect("reset");
    let elbow = env
        .robot(1)
        .model
        .dof_index("left_elbow_joint")
        .expect("G1 elbow");
    let start = env.sim_frame(0, 1).expect("frame").q[elbow];
    let mut actions = vec![0.0f32; 2 * 2 * w];
    for e in 0..2 {
        actions[(e * 2 + 1) * w + elbow] = 2.0;
    }
    for x in &mut actions[2 * w + 19..3 * w] {
        *x = 7.5;
    }
    for _ in 0..5 {
        env.step(&actions, &mut out).expect("step");
        assert!(!out.episode_done.iter().any(|d| *d), "nobody falls");
    }
    for a in 0..2 {
        let (x, y) = (
            env.sim_frame(0, a).expect("0"),
            env.sim_frame(1, a).expect("1"),
        );
        assert_eq!(x.q, y.q, "robot {a}: the H1's padding changed nothing");
    }
    // The critic rows and the state are noise-free: env 0's equal env 1's.
    let cd = spec.critic_dim();
    assert_eq!(out.critic_obs[..2 * cd], out.critic_obs[2 * cd..]);
    let sd = spec.state_dim();
    assert_eq!(out.state[..sd], out.state[sd..]);
    let bent = env.sim_frame(0, 1).expect("frame").q[elbow];
    assert!(bent - start > 0.05, "the G1 elbow moved {start} -> {bent}");
    // Both stand at their own heights: the G1 is shorter.
    let z = |a: usize| env.sim_frame(0, a).expect("frame").root().translation.z;
    let reference = |a: usize| {
        env.track(0).expect("track").frames[a][0]
            .root()
            .translation
            .z
    };
    for a in 0..2 {
        assert!((z(a) - reference(a)).abs() < 0.03, "robot {a} stands");
    }
    assert!(reference(1) < reference(0) - 0.1);
}

#[test]
fn a_robot_count_that_fits_no_agent_count_is_a_config_error() {
    let mut three = robots();
    three.push(Robot::h1());
    let two = robots();
    let lib = library_of(&[&two[0], &two[1]]).expect("library");
    let e = InteractionEnv::with_robots(&cfg("stand"), &three, &lib, 1)
        .err()
        .expect("3 robots for 2 agents");
    assert!(
        matches!(&e, EnvsError::Config { key, message } if key == "robots" && message.contains("3 robots")),
        "{e}"
    );
    // A scripted scene checks its robots against its agents too.
    let o = ScriptOptions {
        agents: 3,
        ..ScriptOptions::stand()
    };
    assert!(scripted_scene(&[&two[0], &two[1]], &o).is_err());
}
