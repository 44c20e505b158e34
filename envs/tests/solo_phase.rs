//! The curriculum's solo phase (`curriculum.solo_iterations`): the first training iterations
//! run with robot–robot collisions off, bit for bit like an env built without them; after
//! the phase the robots touch; the phase rides in the schedule state, so a resume knows
//! where it stands.

use interplay_core::env::{StepOutput, VecMultiAgentEnv};
use interplay_envs::config::ClipSelection;
use interplay_envs::sampling::PhaseSampling;
use interplay_envs::scripted::library;
use interplay_envs::{EnvConfig, InteractionEnv};
use interplay_robot::Robot;

/// The scripted pair whose hands meet, from frame 0, with the robots' contacts recorded.
fn cfg(solo: Option<u64>, robot_collision: bool) -> EnvConfig {
    let mut c = EnvConfig {
        clips: ClipSelection::Clip("reach_hands".into()),
        episode_s: 4.0,
        ..EnvConfig::default()
    };
    c.reset.sampling = PhaseSampling::Start;
    // The scales stay at 1, so that only the solo phase tells the envs apart.
    c.curriculum.enabled = false;
    c.curriculum.solo_iterations = solo;
    c.sim.robot_collision = robot_collision;
    c
}

fn env(c: &EnvConfig) -> InteractionEnv {
    let robot = Robot::h1();
    let lib = library(&robot).expect("scripted library");
    let mut e = InteractionEnv::new(c, &robot, &lib, 2).expect("env builds");
    e.set_recording(true);
    e
}

/// `steps` zero-action steps (after a reset when `reset`), as bytes of every output, and
/// whether any robot measured a partner contact in the episodes that finished.
fn run(e: &mut InteractionEnv, out: &mut StepOutput, steps: usize, reset: bool) -> (Vec<u8>, bool) {
    if reset {
        e.reset(3, out).expect("reset");
    }
    let zeros = vec![0.0; e.spec().n_envs * 2 * e.spec().act_dim()];
    let mut bytes = Vec::new();
    for _ in 0..steps {
        e.step(&zeros, out).expect("step");
        for v in out
            .policy_obs
            .iter()
            .chain(&out.critic_obs)
            .chain(&out.rewards)
        {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
    }
    let touched = e
        .take_records()
        .iter()
        .any(|r| r.pred_contact.iter().flatten().flatten().any(|c| *c));
    (bytes, touched)
}

#[test]
fn solo_iterations_switch_robot_collisions_on_after_the_phase() {
    let steps = 200; // 4 s: whole episodes of the clip
    let mut solo = env(&cfg(Some(2), true));
    let mut apart = env(&cfg(None, false));
    let mut together = env(&cfg(None, true));
    let spec = solo.spec().clone();
    let (mut o1, mut o2, mut o3) = (
        StepOutput::new(&spec),
        StepOutput::new(&spec),
        StepOutput::new(&spec),
    );
    let (b_together, touched) = run(&mut together, &mut o3, steps, true);
    assert!(touched, "the scripted hands meet when the robots collide");

    // Two iterations in the solo phase: exactly the env without robot collisions.
    assert!(solo.curriculum().solo());
    for it in 0..2 {
        let (a, t) = run(&mut solo, &mut o1, steps, it == 0);
        let (b, _) = run(&mut apart, &mut o2, steps, it == 0);
        assert!(a == b, "iteration {it}: solo equals no robot collision");
        assert!(!t, "iteration {it}: no partner contact in the solo phase");
        let m: std::collections::BTreeMap<_, _> = solo.end_iteration().into_iter().collect();
        assert_eq!(m["curriculum/solo"], 1.0, "iteration {it} ran solo");
        apart.end_iteration();
    }
    assert!(!solo.curriculum().solo());
    assert_eq!(solo.curriculum().updates, 2);
    // After the phase the robots collide: from a fresh reset, exactly the colliding env.
    let (a, t) = run(&mut solo, &mut o1, steps, true);
    assert!(t, "partner contact after the solo phase");
    let m: std::collections::BTreeMap<_, _> = solo.end_iteration().into_iter().collect();
    assert_eq!(m["curriculum/solo"], 0.0);
    assert!(
        a == b_together,
        "after the phase: the env with robot collisions"
    );
}

#[test]
fn the_solo_phase_rides_in_the_schedule_state() {
    let done = env(&cfg(Some(2), true));
    let mut state = done.schedule_state();
    assert_eq!(*state.last().unwrap(), 0.0, "no update yet");
    // A resume past the phase collides from its first step.
    *state.last_mut().unwrap() = 2.0;
    let mut resumed = env(&cfg(Some(2), true));
    resumed
        .set_schedule_state(&state)
        .expect("scales, bins, count");
    assert!(!resumed.curriculum().solo());
    assert_eq!(resumed.schedule_state(), state);
    let mut together = env(&cfg(None, true));
    let spec = resumed.spec().clone();
    let (mut o1, mut o2) = (StepOutput::new(&spec), StepOutput::new(&spec));
    let (a, touched) = run(&mut resumed, &mut o1, 200, true);
    assert!(touched);
    assert!(a == run(&mut together, &mut o2, 200, true).0);
    // A checkpoint from before the count was saved (scales and bins) loads as update 0.
    let mut old = env(&cfg(Some(2), true));
    old.set_schedule_state(&state[..state.len() - 1])
        .expect("old layout");
    assert!(old.curriculum().solo());
    for bad in [-1.0, 0.5, f64::NAN] {
        *state.last_mut().unwrap() = bad;
        let err = old.set_schedule_state(&state).expect_err("bad count");
        assert!(err.to_string().contains("update count"), "{err}");
    }
}
