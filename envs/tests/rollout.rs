//! Short rollouts of the interaction env: zero and random actions stay finite, the contract's
//! flags and buffers are consistent, a scripted fall terminates, and a seed gives bit-identical
//! results on 1 and 2 threads.

use interplay_core::env::{
    INFO_LENGTH, INFO_RETURN, INFO_RETURN_UNSCALED, StepOutput, VecMultiAgentEnv,
};
use interplay_envs::config::ClipSelection;
use interplay_envs::sampling::PhaseSampling;
use interplay_envs::scripted::library;
use interplay_envs::{EnvConfig, InteractionEnv};
use interplay_robot::Robot;
use interplay_sim::{Backend, RobotState};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn env(n_envs: usize, cfg: &EnvConfig) -> InteractionEnv {
    let robot = Robot::h1();
    let lib = library(&robot).expect("scripted library");
    InteractionEnv::new(cfg, &robot, &lib, n_envs).expect("env builds")
}

fn short_cfg() -> EnvConfig {
    EnvConfig {
        episode_s: 0.5,
        ..EnvConfig::default()
    }
}

fn rollout(
    env: &mut InteractionEnv,
    steps: usize,
    noise: f32,
    seed: u64,
) -> (StepOutput, Vec<u8>, usize) {
    let spec = env.spec().clone();
    let mut out = StepOutput::new(&spec);
    env.reset(seed, &mut out).expect("reset");
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut bytes = Vec::new();
    let mut episodes = 0;
    for _ in 0..steps {
        let actions: Vec<f32> = (0..spec.n_envs * 2 * spec.act_dim())
            .map(|_| {
                if noise > 0.0 {
                    rng.random_range(-noise..noise)
                } else {
                    0.0
                }
            })
            .collect();
        env.step(&actions, &mut out).expect("step");
        for v in out
            .policy_obs
            .iter()
            .chain(&out.critic_obs)
            .chain(&out.state)
            .chain(&out.rewards)
        {
            assert!(v.is_finite());
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        for e in 0..spec.n_envs {
            let (t, tr) = (
                &out.terminated[2 * e..2 * e + 2],
                &out.truncated[2 * e..2 * e + 2],
            );
            assert_eq!(
                out.episode_done[e],
                t.iter().chain(tr).any(|x| *x),
                "done iff some flag"
            );
            assert!(
                !(t[0] && tr[0] || t[1] && tr[1]),
                "terminated and truncated are exclusive"
            );
            bytes.push(u8::from(out.episode_done[e]));
        }
        episodes += out.episode_info.get(INFO_LENGTH).len() / 2;
    }
    (out, bytes, episodes)
}

#[test]
fn zero_and_random_actions_stay_finite() {
    let mut e = env(2, &short_cfg());
    let (_, _, episodes) = rollout(&mut e, 40, 0.0, 1);
    assert!(
        episodes >= 2,
        "0.5 s episodes end within 40 steps: {episodes}"
    );
    let (out, _, _) = rollout(&mut e, 40, 1.0, 2);
    assert_eq!(out.policy_obs.len(), 2 * 2 * e.spec().policy_dim());
}

#[test]
fn episode_info_logs_every_reward_term() {
    let mut e = env(1, &short_cfg());
    let spec = e.spec().clone();
    let mut out = StepOutput::new(&spec);
    e.reset(3, &mut out).expect("reset");
    let zeros = vec![0.0; 2 * spec.act_dim()];
    let mut seen = false;
    for _ in 0..30 {
        e.step(&zeros, &mut out).expect("step");
        if out.episode_done[0] {
            for t in &spec.reward_terms {
                assert_eq!(
                    out.episode_info.get(&format!("episode_reward/{t}")).len(),
                    2,
                    "{t}"
                );
            }
            seen = true;
            break;
        }
    }
    assert!(seen, "an episode ended");
}

#[test]
fn scripted_fall_terminates_and_partner_is_truncated() {
    let cfg = EnvConfig {
        episode_s: 5.0,
        ..EnvConfig::default()
    };
    let mut e = env(1, &cfg);
    let spec = e.spec().clone();
    let mut out = StepOutput::new(&spec);
    e.reset(4, &mut out).expect("reset");
    // Knock robot 0 over: lay its root 0.3 m above the ground, tilted 90° about y.
    let f = e.sim_frame(0, 0).expect("frame").clone();
    let pose = Isometry3::from_parts(
        Translation3::new(f.root().translation.x - 0.5, 0.0, 0.3),
        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), std::f64::consts::FRAC_PI_2),
    );
    let state = RobotState::at_rest(pose, f.q.clone());
    e.scene_mut(0)
        .expect("scene")
        .set_robot_state(0, &state)
        .expect("set state");
    let zeros = vec![0.0; 2 * spec.act_dim()];
    e.step(&zeros, &mut out).expect("step");
    assert!(out.terminated[0], "the fallen robot terminates");
    assert!(
        !out.terminated[1] && out.truncated[1],
        "its partner is cut off (bootstrapped)"
    );
    assert!(out.episode_done[0]);
    let fired = ["anchor_height", "anchor_orientation", "ground_contact"]
        .iter()
        .any(|k| out.episode_info.get(&format!("termination/{k}")).first() == Some(&1.0));
    assert!(fired, "an anchor or ground termination is logged");
    assert!(out.rewards.iter().all(|r| r.is_finite()));
}

#[test]
fn same_seed_same_bytes_on_one_and_two_threads() {
    let cfg = EnvConfig {
        episode_s: 0.3,
        clips: ClipSelection::All,
        ..EnvConfig::default()
    };
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        pool.install(|| {
            let mut e = env(3, &cfg);
            rollout(&mut e, 25, 0.5, 9).1
        })
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a.len(), b.len());
    assert!(a == b, "1-thread and 2-thread rollouts differ");
}

#[test]
fn start_sampling_round_robin_records_every_clip() {
    let mut cfg = EnvConfig {
        episode_s: 0.2,
        ..EnvConfig::default()
    };
    cfg.reset.sampling = PhaseSampling::Start;
    cfg.reset.clip_order = interplay_envs::sampling::ClipOrder::RoundRobin;
    let mut e = env(2, &cfg);
    e.set_recording(true);
    rollout(&mut e, 11, 0.0, 5);
    let records = e.take_records();
    assert!(records.len() >= 2);
    let clips: std::collections::BTreeSet<_> = records.iter().map(|r| r.clip.clone()).collect();
    assert_eq!(clips.len(), 2, "round robin visits both clips: {clips:?}");
    for r in &records {
        // 10 steps + the initial frame, tracked keypoints of both agents.
        assert_eq!(r.pred[0].len(), r.gt[0].len());
        assert_eq!(r.pred[0][0].len(), 23);
    }
    let report = interplay_envs::EvalReport::from_records(&records);
    assert_eq!(report.per_category.len(), 2);
    assert!(report.all.g_mpjpe_mm.is_finite());
}

#[test]
fn end_iteration_advances_the_curriculum_and_its_state_round_trips() {
    let mut e = env(2, &short_cfg());
    let _ = rollout(&mut e, 10, 0.0, 3);
    let metrics: std::collections::BTreeMap<String, f64> = e.end_iteration().into_iter().collect();
    let s = metrics["curriculum/s"];
    assert!(s > 0.0 && s.is_finite(), "s = {s}");
    // The paper's rule: α = 1 when s < 1, else 1/√s; the tracking scale starts at 1.
    let alpha = if s < 1.0 { 1.0 } else { 1.0 / s.sqrt() };
    assert!((metrics["curriculum/alpha"] - alpha).abs() < 1e-12);
    let tracking = alpha.clamp(0.25, 1.0);
    assert!((metrics["curriculum/tracking_scale"] - tracking).abs() < 1e-12);
    assert!(
        (metrics["curriculum/interaction_scale"] - (1.0 / alpha).clamp(1.0, 4.0)).abs() < 1e-12
    );
    assert_eq!(
        e.schedule_state()[..2],
        [tracking, (1.0 / alpha).clamp(1.0, 4.0)]
    );

    // No steps since the last update: s is undefined and left out of the metrics.
    let idle: Vec<String> = e.end_iteration().into_iter().map(|(k, _)| k).collect();
    assert!(!idle.contains(&"curriculum/s".to_owned()));

    let mut fresh = env(1, &short_cfg());
    fresh.set_schedule_state(&[0.5, 2.0]).expect("two scales");
    assert_eq!(fresh.schedule_state()[..2], [0.5, 2.0]);
    // The failure bins ride along and round-trip.
    let mut full = fresh.schedule_state();
    full[2] = 0.25;
    fresh.set_schedule_state(&full).expect("scales and bins");
    assert_eq!(fresh.schedule_state(), full);
    let err = fresh.set_schedule_state(&[1.0]).expect_err("one value");
    assert!(err.to_string().contains("2 curriculum scales"), "{err}");
}

/// The unscaled return of a zero-action episode does not depend on the curriculum scales
/// (it equals the return at scales 1), while the logged return does.
#[test]
fn unscaled_return_ignores_curriculum_scales() {
    let episode = |tracking: f64, interaction: f64| -> (f32, f32) {
        let mut e = env(1, &short_cfg());
        e.set_curriculum_scales(tracking, interaction);
        let spec = e.spec().clone();
        let mut out = StepOutput::new(&spec);
        e.reset(5, &mut out).expect("reset");
        let zeros = vec![0.0; 2 * spec.act_dim()];
        for _ in 0..40 {
            e.step(&zeros, &mut out).expect("step");
            if out.episode_done[0] {
                let ret = out.episode_info.get(INFO_RETURN)[0];
                let raw = out.episode_info.get(INFO_RETURN_UNSCALED)[0];
                return (ret, raw);
            }
        }
        panic!("0.5 s episode did not end within 40 steps");
    };
    let (ret1, raw1) = episode(1.0, 1.0);
    assert_eq!(ret1, raw1, "scales 1: both returns agree");
    let (ret2, raw2) = episode(0.5, 2.0);
    assert!((raw2 - ret1).abs() <= 1e-4 * ret1.abs(), "{raw2} vs {ret1}");
    assert!(
        (ret2 - ret1).abs() > 1.0,
        "scaled return moved: {ret2} vs {ret1}"
    );
}

#[test]
fn action_offset_sets_targets_around_the_default_pose_or_the_reference() {
    use interplay_envs::config::{ActionConfig, ActionOffset};
    let robot = Robot::h1();
    let scale = robot.config.action_scale;
    for offset in [ActionOffset::Default, ActionOffset::Reference] {
        let cfg = EnvConfig {
            action: ActionConfig {
                offset,
                ..ActionConfig::default()
            },
            reset: interplay_envs::sampling::ResetConfig {
                sampling: PhaseSampling::Start,
                ..Default::default()
            },
            ..short_cfg()
        };
        let mut e = env(1, &cfg);
        let spec = e.spec().clone();
        let j = spec.act_dim();
        let mut out = StepOutput::new(&spec);
        e.reset(0, &mut out).expect("reset");
        let (clip, frame) = e.phase(0).expect("phase");
        let reference: Vec<Vec<f64>> = (0..2)
            .map(|a| e.track(clip).expect("track").frames[a][frame].q.clone())
            .collect();
        let actions: Vec<f32> = (0..2 * j).map(|i| 0.1 * (i % 7) as f32 - 0.3).collect();
        e.step(&actions, &mut out).expect("step");
        for a in 0..2 {
            let targets = e
                .scene_mut(0)
                .expect("scene")
                .targets(a)
                .expect("targets")
                .to_vec();
            for (k, t) in targets.iter().enumerate() {
                let base = match offset {
                    ActionOffset::Default => robot.default_q()[k],
                    ActionOffset::Reference => reference[a][k],
                };
                let want = base + scale * f64::from(actions[a * j + k]);
                assert!(
                    (t - want).abs() < 1e-6,
                    "{offset:?} agent {a} joint {k}: {t} vs {want}"
                );
            }
        }
    }
}

#[test]
fn fall_fraction_is_logged_per_agent_episode() {
    use interplay_core::env::INFO_FELL;
    let mut e = env(1, &short_cfg());
    let spec = e.spec().clone();
    let mut out = StepOutput::new(&spec);
    e.reset(1, &mut out).expect("reset");
    let zeros = vec![0.0; 2 * spec.act_dim()];
    // An episode that reaches its time limit: nobody fell.
    let mut fell = Vec::new();
    while fell.is_empty() {
        e.step(&zeros, &mut out).expect("step");
        fell.extend_from_slice(out.episode_info.get(INFO_FELL));
    }
    assert_eq!(fell, [0.0, 0.0], "a time-limit episode logs no fall");
    // Knock robot 0 over: one fall, its partner cut off.
    let f = e.sim_frame(0, 0).expect("frame").clone();
    let pose = Isometry3::from_parts(
        Translation3::new(f.root().translation.x - 0.5, 0.0, 0.3),
        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), std::f64::consts::FRAC_PI_2),
    );
    let scene = e.scene_mut(0).expect("scene");
    scene
        .set_robot_state(0, &RobotState::at_rest(pose, f.q.clone()))
        .expect("state");
    e.step(&zeros, &mut out).expect("step");
    assert_eq!(out.episode_info.get(INFO_FELL), [1.0, 0.0]);
}

/// The curriculum's fall share is the share of the episodes finished since the last update
/// in which a robot fell, counted here from the step outputs.
#[test]
fn the_curriculum_counts_the_episodes_that_ended_in_a_fall() {
    let mut e = env(4, &short_cfg());
    let spec = e.spec().clone();
    let mut out = StepOutput::new(&spec);
    e.reset(7, &mut out).expect("reset");
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (mut fell, mut finished) = (0, 0);
    for _ in 0..120 {
        // Strong random actions: some robots fall, others reach the time limit.
        let actions: Vec<f32> = (0..spec.n_envs * 2 * spec.act_dim())
            .map(|_| rng.random_range(-3.0..3.0))
            .collect();
        e.step(&actions, &mut out).expect("step");
        for env in 0..spec.n_envs {
            if out.episode_done[env] {
                finished += 1;
                fell += usize::from(out.terminated[2 * env..2 * env + 2].iter().any(|t| *t));
            }
        }
    }
    assert!(
        fell > 0 && fell < finished,
        "{fell} of {finished}: both kinds of ending"
    );
    let metrics: std::collections::BTreeMap<String, f64> = e.end_iteration().into_iter().collect();
    assert_eq!(
        metrics["curriculum/fall_share"],
        fell as f64 / finished as f64
    );
    // Counted afresh after each update: no episode since, no share.
    let idle: Vec<String> = e.end_iteration().into_iter().map(|(k, _)| k).collect();
    assert!(!idle.contains(&"curriculum/fall_share".to_owned()));
}
