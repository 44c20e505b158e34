//! Reference tracks: resampling to the control rate, finite-difference velocities, scripted
//! contact masks, and the observation layout.

use approx::assert_relative_eq;
use interplay_envs::obs::ObsTermSpec;
use interplay_envs::reference::ReferenceTrack;
use interplay_envs::scripted::{ScriptOptions, library, scripted_pair};
use interplay_envs::{EnvConfig, InteractionEnv};
use interplay_robot::Robot;

#[test]
fn resampling_and_velocities() {
    let robot = Robot::h1();
    let pair = scripted_pair(&robot, &ScriptOptions::reach_hands()).expect("pair");
    assert_eq!(pair.agents[0].frames(), 91, "3 s at 30 fps");
    let track = ReferenceTrack::build(&pair, &[&robot; 2], 0.02).expect("track");
    assert_eq!(track.len(), 151, "3 s at 50 Hz");
    let sp = robot
        .model
        .dof_index("left_shoulder_pitch_joint")
        .expect("joint");
    let f = &track.frames[0];
    // Central difference of q at an interior frame.
    let k = 40;
    assert_relative_eq!(
        f[k].qd[sp],
        (f[k + 1].q[sp] - f[k - 1].q[sp]) / 0.04,
        epsilon = 1e-12
    );
    assert!(
        f[k].qd[sp] < 0.0,
        "the shoulder pitches forward (negative) while reaching"
    );
    // Keypoint velocities follow the keypoints.
    let h = robot.keypoints().index("left_hand_link").expect("hand");
    let fd = (f[k + 1].keypoints[h] - f[k - 1].keypoints[h]) / 0.04;
    assert_relative_eq!(f[k].keypoint_vel[h], fd, epsilon = 1e-12);
    // Agent 1 faces agent 0: its root is rotated by π.
    assert!(track.frames[1][0].root().translation.x > track.frames[0][0].root().translation.x);
}

#[test]
fn scripted_contacts_appear_only_when_hands_meet() {
    let robot = Robot::h1();
    let lib = library(&robot).expect("lib");
    let reach = &lib[0];
    let first = reach.agents[0]
        .contact
        .iter()
        .position(|m| m.iter().any(|c| *c))
        .expect("the hands meet");
    assert!(first > 10, "no contact at the start");
    let elbow = robot.model.link_index("left_elbow_link").expect("elbow");
    assert!(
        reach.agents[0].contact.last().is_some_and(|m| m[elbow]),
        "the left hand (on the elbow link) holds contact"
    );
    assert!(
        reach.agents[1].contact[first].iter().any(|c| *c),
        "both agents' masks mark it"
    );
    assert!(
        lib[1]
            .agents
            .iter()
            .all(|a| a.contact.iter().flatten().all(|c| !c)),
        "standing: no contact"
    );
}

#[test]
fn observation_layout_sums_to_the_spaces() {
    let robot = Robot::h1();
    let lib = library(&robot).expect("lib");
    let env = InteractionEnv::new(&EnvConfig::default(), &robot, &lib, 1).expect("env");
    let spec = interplay_core::env::VecMultiAgentEnv::spec(&env);
    let layout = env.observation_layout(0);
    let (p, c, s) = (layout.policy, layout.critic, layout.state);
    let sum = |g: &[(&str, usize)]| g.iter().map(|x| x.1).sum::<usize>();
    assert_eq!(sum(&p), spec.policy_dim());
    assert_eq!(sum(&c), spec.critic_dim());
    assert_eq!(2 * sum(&s), spec.state_dim());
    assert_eq!(spec.agent_names, ["humanoid_0", "humanoid_1"]);
    let part = p
        .iter()
        .find(|x| x.0 == "partner_summary")
        .expect("partner summary");
    assert_eq!(
        part.1,
        6 * 8,
        "8 interaction keypoints, position and velocity"
    );
    assert_eq!(env.reward_table().len(), spec.reward_terms.len());
}

/// The spaces report the 0/1 contact masks as `[0, 1]` (widened by a term's noise) and every
/// other term as unbounded, per value, in the layout's order; the global state is every
/// agent's `state` terms.
#[test]
fn spaces_bound_the_contact_masks_and_nothing_else() {
    let robot = Robot::h1();
    let lib = library(&robot).expect("lib");
    let mut cfg = EnvConfig::default();
    // Noise on a mask widens its bounds by the noise.
    let noisy = ObsTermSpec::WithNoise {
        term: "contact_state".into(),
        noise: 0.1,
    };
    let at = cfg
        .observations
        .policy
        .iter()
        .position(|t| *t == ObsTermSpec::Name("contact_state".into()))
        .expect("the default policy observes contact_state");
    cfg.observations.policy[at] = noisy;
    let env = InteractionEnv::new(&cfg, &robot, &lib, 1).expect("env");
    let spec = interplay_core::env::VecMultiAgentEnv::spec(&env);
    let layout = env.observation_layout(0);
    let want = |group: &[(&str, usize)], noisy: &str| -> Vec<(f32, f32)> {
        group
            .iter()
            .flat_map(|&(term, dim)| {
                let b = match term {
                    t if t == noisy => (-0.1, 1.1),
                    "contact_state" | "ref_contact_self" | "ref_contact_partner" => (0.0, 1.0),
                    _ => (f32::NEG_INFINITY, f32::INFINITY),
                };
                std::iter::repeat_n(b, dim)
            })
            .collect()
    };
    let got = |b: &interplay_core::spaces::BoxSpace| -> Vec<(f32, f32)> {
        b.low()
            .iter()
            .copied()
            .zip(b.high().iter().copied())
            .collect()
    };
    let policy = want(&layout.policy, "contact_state");
    assert_eq!(got(&spec.policy_obs_space), policy);
    assert_eq!(got(&spec.agents[1].policy_obs), policy);
    let masks = policy.iter().filter(|b| b.0.is_finite()).count();
    assert_eq!(
        masks,
        3 * robot.model.links.len(),
        "three masks of one value per link"
    );
    assert_eq!(got(&spec.critic_obs_space), want(&layout.critic, ""));
    let state = want(&layout.state, "");
    assert_eq!(got(&spec.state_space), [state.clone(), state].concat());
}
