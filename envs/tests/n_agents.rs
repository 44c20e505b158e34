//! A scene of three robots: the agent count comes from the clips, every per-agent buffer has
//! one entry per robot, partner terms have one block per other agent, and each robot is
//! simulated on its own (the third one falls under gravity, takes its own actions).

mod common;
use common::{dim_of, offset_of};

use approx::assert_relative_eq;
use interplay_core::env::{StepOutput, VecMultiAgentEnv};
use interplay_envs::bodies::BodySets;
use interplay_envs::config::ClipSelection;
use interplay_envs::metrics::EpisodeRecord;
use interplay_envs::rewards::{Interaction, interaction_reward, interaction_rewards};
use interplay_envs::sampling::PhaseSampling;
use interplay_envs::scripted::{ScriptOptions, scripted_pair};
use interplay_envs::terminations::TerminationReason;
use interplay_envs::{EnvConfig, EvalReport, InteractionEnv, ReferencePair};
use interplay_robot::Robot;
use interplay_sim::{Backend, RobotState};
use nalgebra::{Translation3, UnitQuaternion, Vector3};

const GRAVITY: f64 = 9.81;

fn three(robot: &Robot) -> ReferencePair {
    scripted_pair(
        robot,
        &ScriptOptions {
            name: "stand_three".into(),
            agents: 3,
            ..ScriptOptions::stand()
        },
    )
    .expect("three-robot clip")
}

/// Every episode starts at frame 0 with the exact reference joints, lasting longer than the
/// tests run.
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

#[test]
fn three_robot_scene_has_per_agent_spaces_and_partner_blocks() {
    let robot = Robot::h1();
    let lib = vec![three(&robot)];
    let mut env = InteractionEnv::new(&cfg("stand_three"), &robot, &lib, 2).expect("env");
    let two = InteractionEnv::new(
        &cfg("stand"),
        &robot,
        &interplay_envs::scripted::library(&robot).expect("library"),
        1,
    )
    .expect("two-robot env");
    let spec = env.spec().clone();
    assert_eq!(env.n_agents(), 3);
    assert_eq!(spec.agent_names, ["humanoid_0", "humanoid_1", "humanoid_2"]);
    let (layout, two_layout) = (env.observation_layout(0), two.observation_layout(0));
    let sum = |g: &[(&str, usize)]| g.iter().map(|(_, d)| d).sum::<usize>();
    assert_eq!(spec.policy_dim(), sum(&layout.policy));
    assert_eq!(spec.critic_dim(), sum(&layout.critic));
    assert_eq!(spec.state_dim(), 3 * sum(&layout.state));
    // Partner terms: one block per other agent, twice the two-robot size; own terms unchanged.
    for term in ["partner_summary", "ref_contact_partner"] {
        assert_eq!(
            dim_of(&layout.policy, term),
            2 * dim_of(&two_layout.policy, term)
        );
    }
    let interaction = BodySets::resolve(&EnvConfig::default().bodies, &robot)
        .expect("sets")
        .interaction;
    let interaction_kps = dim_of(&two_layout.policy, "partner_summary") / 6;
    assert_eq!(interaction_kps, interaction.len());
    for term in ["joint_pos_rel", "ref_body_pos_h", "ref_contact_self"] {
        assert_eq!(
            dim_of(&layout.policy, term),
            dim_of(&two_layout.policy, term)
        );
    }

    let mut out = StepOutput::new(&spec);
    env.reset(3, &mut out).expect("reset");
    assert_eq!(out.policy_obs.len(), 2 * 3 * spec.policy_dim());
    assert_eq!(out.state.len(), 2 * spec.state_dim());
    assert_eq!(out.rewards.len(), 2 * 3);
    let pd = spec.policy_dim();
    let at = offset_of(&layout.policy, "partner_summary");
    // The first vector of partner block j is the j-th other agent's first interaction
    // keypoint relative to my root, rotated into my heading (yaw) frame.
    for me in 0..3 {
        let my_root = *env.sim_frame(0, me).expect("frame").root();
        let yaw = my_root.rotation.euler_angles().2;
        let unyaw = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), -yaw);
        let partners: Vec<usize> = (0..3).filter(|&p| p != me).collect();
        for (block, &p) in partners.iter().enumerate() {
            let kp = env.sim_frame(0, p).expect("frame").keypoints[interaction[0]];
            let expected = unyaw * (kp - my_root.translation.vector);
            let row = &out.policy_obs[me * pd..(me + 1) * pd];
            let v = &row[at + block * 6 * interaction_kps..][..3];
            for (o, x) in v.iter().zip(expected.iter()) {
                assert_relative_eq!(f64::from(*o), *x, epsilon = 1e-5);
            }
        }
    }
    // agent_id in the critic rows is 0, 1, 2.
    let cd = spec.critic_dim();
    let id_at = offset_of(&layout.critic, "agent_id");
    for a in 0..3 {
        assert_eq!(out.critic_obs[a * cd + id_at], a as f32);
    }
}

#[test]
fn third_robot_falls_under_gravity_and_takes_its_own_actions() {
    let robot = Robot::h1();
    let lib = vec![three(&robot)];
    let mut env = InteractionEnv::new(&cfg("stand_three"), &robot, &lib, 2).expect("env");
    let spec = env.spec().clone();
    let (n, j) = (3, spec.act_dim());
    let mut out = StepOutput::new(&spec);
    env.reset(5, &mut out).expect("reset");
    let start: Vec<Vec<_>> = (0..2)
        .map(|e| {
            (0..n)
                .map(|a| env.sim_frame(e, a).expect("frame").clone())
                .collect()
        })
        .collect();

    // Env 0: lift robot 2 by 0.15 m at rest; with PD holding the reference pose it falls
    // as one rigid body: Δz = ½ g t², v = −g t, while robots 0 and 1 keep standing.
    let lift = 0.15;
    let f = &start[0][2];
    let mut pose = *f.root();
    pose.translation = Translation3::from(pose.translation.vector + Vector3::new(0.0, 0.0, lift));
    env.scene_mut(0)
        .expect("scene")
        .set_robot_state(2, &RobotState::at_rest(pose, f.q.clone()))
        .expect("lift");

    // Env 1: only robot 2 bends its left elbow (action 2 → target default + 2 × scale).
    let elbow = robot.model.dof_index("left_elbow_joint").expect("elbow");
    let mut actions = vec![0.0f32; 2 * n * j];
    actions[(n + 2) * j + elbow] = 2.0;

    let steps = 4;
    for _ in 0..steps {
        env.step(&actions, &mut out).expect("step");
        assert!(out.rewards.iter().all(|r| r.is_finite()));
        assert!(out.policy_obs.iter().all(|v| v.is_finite()));
        assert!(out.state.iter().all(|v| v.is_finite()));
        assert!(!out.episode_done.iter().any(|d| *d), "nobody terminates");
    }
    let t = steps as f64 * env.control_dt();
    let z = |e: usize, a: usize| env.sim_frame(e, a).expect("frame").root().translation.z;
    let drop = lift + start[0][2].root().translation.z - z(0, 2);
    assert!(
        (drop - 0.5 * GRAVITY * t * t).abs() < 0.004,
        "robot 2 fell {drop} m in {t} s, free fall is {}",
        0.5 * GRAVITY * t * t
    );
    let vz = env.sim_frame(0, 2).expect("frame").link_linvel[0].z;
    assert!(
        (vz + GRAVITY * t).abs() < 0.05,
        "vz {vz}, −g t = {}",
        -GRAVITY * t
    );
    // Robots 0 and 1 only settle on their feet, exactly as in env 1 where nobody was lifted:
    // the third robot's state does not leak into theirs.
    for (a, standing) in start[0].iter().enumerate().take(2) {
        assert!(
            (z(0, a) - standing.root().translation.z).abs() < 0.025,
            "robot {a} keeps standing"
        );
        assert_relative_eq!(z(0, a), z(1, a), epsilon = 1e-9);
    }
    // The airborne robot tracks worst: its per-agent reward is the lowest of the env.
    assert!(
        out.rewards[2] < out.rewards[0].min(out.rewards[1]),
        "rewards {:?}",
        &out.rewards[..3]
    );

    let q = |a: usize| env.sim_frame(1, a).expect("frame").q[elbow];
    let moved = q(2) - start[1][2].q[elbow];
    assert!(
        moved > 0.05,
        "robot 2's elbow moved {moved} rad toward its target"
    );
    for (a, idle) in start[1].iter().enumerate().take(2) {
        assert!(
            (q(a) - idle.q[elbow]).abs() < 0.02,
            "robot {a}'s elbow stays"
        );
    }
}

#[test]
fn clips_of_different_agent_counts_are_a_config_error() {
    let robot = Robot::h1();
    let mut lib = interplay_envs::scripted::library(&robot).expect("library");
    lib.push(three(&robot));
    let cfg = EnvConfig {
        clips: ClipSelection::All,
        ..EnvConfig::default()
    };
    let err = InteractionEnv::new(&cfg, &robot, &lib, 1)
        .err()
        .expect("mixed agent counts")
        .to_string();
    assert!(err.starts_with("clips:"), "{err}");
    assert!(
        err.contains("stand_three") && err.contains("3 agents"),
        "{err}"
    );
}

fn v(x: f64) -> Vector3<f64> {
    Vector3::new(x, 0.0, 0.0)
}

#[test]
fn interaction_reward_of_three_agents_pools_each_agents_pairs() {
    let p = Interaction::default();
    // One keypoint each on the x axis; agents 0 and 1 interact (0.5 m apart) and track
    // exactly, agent 2 stands 3 m off and is 0.3 m too far.
    let reference = [[v(0.0)], [v(0.5)], [v(3.0)]];
    let sim = [[v(0.0)], [v(0.5)], [v(3.3)]];
    let s: Vec<&[Vector3<f64>]> = sim.iter().map(|x| &x[..]).collect();
    let r: Vec<&[Vector3<f64>]> = reference.iter().map(|x| &x[..]).collect();
    let mut out = [f64::NAN; 3];
    interaction_rewards(&s, &r, &p, &mut out);

    // E = ½ m/max(|Δsim|, d_min) + ½ m/max(|Δref|, d_min), m = ‖Δsim − Δref‖.
    let e = |ds: f64, dr: f64| 0.5 * (ds - dr).abs() / ds + 0.5 * (ds - dr).abs() / dr;
    let (e02, e12) = (e(3.3, 3.0), e(2.8, 2.5));
    // Agent 0: pairs (0,1) at 0.5 m with E = 0 and (0,2) at 3 m, weight e^(−2.5/σ_iw).
    let w02 = (-(3.0 - 0.5) / p.sigma_iw).exp();
    let r0 = (-p.sigma_int * (w02 * e02) / (1.0 + w02)).exp();
    // Agent 1: (0,1) and (1,2) at 2.5 m.
    let w12 = (-(2.5 - 0.5) / p.sigma_iw).exp();
    let r1 = (-p.sigma_int * (w12 * e12) / (1.0 + w12)).exp();
    // Agent 2: (0,2) at 3 m and (1,2) at 2.5 m, the nearer weighted 1.
    let w = (-(3.0 - 2.5) / p.sigma_iw).exp();
    let r2 = (-p.sigma_int * (e12 + w * e02) / (1.0 + w)).exp();
    assert_relative_eq!(out[0], r0, max_relative = 1e-12);
    assert_relative_eq!(out[1], r1, max_relative = 1e-12);
    assert_relative_eq!(out[2], r2, max_relative = 1e-12);
    assert!(out[0] > 1.0 - 1e-9 && out[1] > 1.0 - 1e-7, "{out:?}");
    assert!(
        out[2] < 0.9,
        "the off agent is judged on its own pairs: {out:?}"
    );

    // Two agents: both get the pair function's (the paper's team) value, bit for bit.
    let mut pair = [f64::NAN; 2];
    interaction_rewards(&s[1..], &r[1..], &p, &mut pair);
    let team = interaction_reward([s[1], s[2]], [r[1], r[2]], &p);
    assert_eq!(pair, [team, team]);
    assert_relative_eq!(team, (-p.sigma_int * e12).exp(), max_relative = 1e-12);
    // One agent alone has no pair to mismatch.
    let mut alone = [f64::NAN];
    interaction_rewards(&s[..1], &r[..1], &p, &mut alone);
    assert_eq!(alone, [1.0]);
}

#[test]
fn three_robot_records_count_every_robot() {
    let mut ok = EpisodeRecord::new("c", "trio", 3);
    let mut fell = EpisodeRecord::new("c", "trio", 3);
    for r in [&mut ok, &mut fell] {
        for a in 0..3 {
            r.gt[a] = vec![vec![Vector3::zeros()]; 2];
            r.pred[a] = vec![vec![Vector3::new(0.001 * (a + 1) as f64, 0.0, 0.0)]; 2];
            r.ref_contact[a] = vec![vec![a == 0]; 2];
            r.pred_contact[a] = vec![vec![true]; 2];
        }
    }
    fell.terminated[2] = true;
    fell.reasons[2] = Some(TerminationReason::AnchorHeight);
    assert!(ok.success() && !fell.success());
    let rep = EvalReport::from_records(&[ok, fell.clone()]);
    assert_relative_eq!(rep.all.success_rate, 0.5);
    assert_relative_eq!(rep.all.robot_success_rate, 5.0 / 6.0);
    // Mean over agents and frames of 1, 2 and 3 mm.
    assert_relative_eq!(rep.all.g_mpjpe_mm, 2.0, epsilon = 1e-9);
    // Per sequence: TP 2 (agent 0), FP 4 (agents 1, 2): F1 = 4 / 8.
    assert_relative_eq!(rep.all.contact_f1.expect("defined"), 0.5);
    let o = fell.outcome(0.02);
    assert_eq!(o.agents.len(), 3);
    assert_eq!(o.agents[2].termination.as_deref(), Some("anchor_height"));
    assert_eq!(o.agents[0].termination, None);
}
