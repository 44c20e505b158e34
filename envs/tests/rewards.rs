//! Every reward term, the curriculum and the terminations against hand-computed values.

use approx::assert_relative_eq;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use serde_json::json;

use interplay_envs::bodies::{BodySets, BodySetsConfig};
use interplay_envs::context::{AgentStep, JointLimits, StepContext};
use interplay_envs::curriculum::{Curriculum, CurriculumConfig, gain};
use interplay_envs::reference::{BodyFrame, kinematic_frames};
use interplay_envs::rewards::{
    BUILTIN_FUNCTIONS, Interaction, RewardGroup, RewardTermSpec, build_terms,
    expected_contact_reward, interaction_reward, lookup, unexpected_contact_penalty,
};
use interplay_envs::terminations::{TerminationConfig, TerminationReason};
use interplay_robot::Robot;

struct Fixture {
    sets: BodySets,
    limits: JointLimits,
    frames: [BodyFrame; 2],
    zeros: Vec<Vector3<f64>>,
    mask: Vec<bool>,
    q0: Vec<f64>,
}

fn fixture() -> Fixture {
    let robot = Robot::h1();
    let sets = BodySets::resolve(&BodySetsConfig::default(), &robot).expect("sets");
    let q = robot.default_q().to_vec();
    let pose = |x: f64, yaw: f64| {
        Isometry3::from_parts(
            Translation3::new(x, 0.0, 1.0),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
        )
    };
    let f0 =
        kinematic_frames(&robot, &[pose(-0.4, 0.0)], std::slice::from_ref(&q), 0.02).expect("fk");
    let f1 = kinematic_frames(
        &robot,
        &[pose(0.4, std::f64::consts::PI)],
        std::slice::from_ref(&q),
        0.02,
    )
    .expect("fk");
    let (lower, upper) = robot.model.position_limits();
    let limits = JointLimits {
        lower,
        upper,
        effort: vec![100.0; q.len()],
        default_q: q.clone(),
    };
    Fixture {
        zeros: vec![Vector3::zeros(); sets.n_links],
        mask: vec![false; sets.n_links],
        sets,
        limits,
        frames: [f0[0].clone(), f1[0].clone()],
        q0: q,
    }
}

struct Case<'a> {
    sim: [BodyFrame; 2],
    ground: [Vec<Vector3<f64>>; 2],
    robot: [Vec<Vector3<f64>>; 2],
    masks: [Vec<bool>; 2],
    torques: Vec<f64>,
    action: Vec<f64>,
    last: Vec<f64>,
    terminated: [bool; 2],
    fx: &'a Fixture,
}

impl<'a> Case<'a> {
    fn new(fx: &'a Fixture) -> Self {
        let n = fx.q0.len();
        Case {
            sim: fx.frames.clone(),
            ground: [fx.zeros.clone(), fx.zeros.clone()],
            robot: [fx.zeros.clone(), fx.zeros.clone()],
            masks: [fx.mask.clone(), fx.mask.clone()],
            torques: vec![0.0; n],
            action: vec![0.0; n],
            last: vec![0.0; n],
            terminated: [false; 2],
            fx,
        }
    }
    fn agent(&self, a: usize) -> AgentStep<'_> {
        AgentStep {
            sets: &self.fx.sets,
            limits: &self.fx.limits,
            sim: &self.sim[a],
            reference: &self.fx.frames[a],
            ref_contact: &self.masks[a],
            ground_force: &self.ground[a],
            robot_force: &self.robot[a],
            torques: &self.torques,
            action: &self.action,
            last_action: &self.last,
            terminated: self.terminated[a],
        }
    }
    fn eval(&self, function: &str, params: serde_json::Value) -> [f64; 2] {
        let spec = Some(RewardTermSpec::new(function, 1.0, params));
        let terms = build_terms([(&"t".to_string(), &spec)]).expect("builds");
        let ctx = StepContext {
            agents: &[self.agent(0), self.agent(1)],
            dt: 0.02,
        };
        let mut out = [f64::NAN; 2];
        terms[0].term.compute(&ctx, &mut out);
        out
    }
}

fn shift(f: &mut BodyFrame, d: Vector3<f64>) {
    for p in &mut f.link_pose {
        p.translation.vector += d;
    }
    for k in &mut f.keypoints {
        *k += d;
    }
}

#[test]
fn registry_is_sorted_and_complete() {
    assert!(
        BUILTIN_FUNCTIONS.windows(2).all(|w| w[0].name < w[1].name),
        "sorted for binary search"
    );
    for e in BUILTIN_FUNCTIONS {
        assert!(lookup(e.name).is_some());
    }
    assert_eq!(
        lookup("interaction_exp").map(|e| e.default_group),
        Some(RewardGroup::Interaction)
    );
}

#[test]
fn tracking_terms_are_one_at_zero_error() {
    let fx = fixture();
    let c = Case::new(&fx);
    for e in BUILTIN_FUNCTIONS
        .iter()
        .filter(|e| e.default_group == RewardGroup::Tracking)
    {
        let v = c.eval(e.name, json!({}));
        let want = if e.name == "track_body_pos_extended_exp" {
            1.5
        } else {
            1.0
        };
        assert_relative_eq!(v[0], want, epsilon = 1e-12);
        assert_relative_eq!(v[1], want, epsilon = 1e-12);
    }
}

#[test]
fn hover_joint_terms_match_hand_values() {
    let fx = fixture();
    let mut c = Case::new(&fx);
    c.sim[0].q.iter_mut().for_each(|q| *q += 0.1);
    c.sim[1].qd.iter_mut().for_each(|q| *q += 2.0);
    let pos = c.eval("track_joint_pos_exp", json!({"sigma": 0.5}));
    assert_relative_eq!(pos[0], (-0.01f64 / 0.5).exp(), epsilon = 1e-12);
    assert_relative_eq!(pos[1], 1.0);
    let vel = c.eval("track_joint_vel_exp", json!({"sigma": 1.0}));
    assert_relative_eq!(vel[1], (-4.0f64).exp(), epsilon = 1e-12);
}

#[test]
fn hover_body_position_terms() {
    let fx = fixture();
    let mut c = Case::new(&fx);
    shift(&mut c.sim[0], Vector3::new(0.1, 0.0, 0.0));
    // mean over bodies and xyz of squared differences: 0.01 / 3.
    let e = 0.01 / 3.0;
    let ext = c.eval("track_body_pos_extended_exp", json!({}));
    assert_relative_eq!(
        ext[0],
        0.5 * (-e / 0.5f64).exp() + (-e / 0.03f64).exp(),
        epsilon = 1e-12
    );
    let vr = c.eval("track_vr_keypoints_exp", json!({"sigma": 0.03}));
    assert_relative_eq!(vr[0], (-e / 0.03f64).exp(), epsilon = 1e-12);
    c.sim[0]
        .keypoint_vel
        .iter_mut()
        .for_each(|v| *v += Vector3::new(0.0, 3.0, 0.0));
    let lv = c.eval("track_body_lin_vel_exp", json!({"sigma": 10.0}));
    assert_relative_eq!(lv[0], (-3.0f64 / 10.0).exp(), epsilon = 1e-12);
    let bm = c.eval("motion_body_lin_vel_exp", json!({"std": 1.0}));
    assert_relative_eq!(bm[0], (-9.0f64).exp(), epsilon = 1e-12);
}

#[test]
fn beyondmimic_anchor_and_relative_body_terms() {
    let fx = fixture();
    let mut c = Case::new(&fx);
    // Planar offsets are removed by re-anchoring; the global anchor term sees them.
    shift(&mut c.sim[0], Vector3::new(0.5, 0.2, 0.0));
    assert_relative_eq!(
        c.eval("motion_body_pos_exp", json!({}))[0],
        1.0,
        epsilon = 1e-12
    );
    assert_relative_eq!(
        c.eval("motion_global_anchor_pos_exp", json!({"std": 0.3}))[0],
        (-0.29f64 / 0.09).exp(),
        epsilon = 1e-12
    );
    // A height offset is kept (the reference keeps its anchor height).
    shift(&mut c.sim[0], Vector3::new(0.0, 0.0, 0.1));
    assert_relative_eq!(
        c.eval("motion_body_pos_exp", json!({"std": 0.3}))[0],
        (-0.01f64 / 0.09).exp(),
        epsilon = 1e-9
    );
    // Rotating every link by 0.2 rad about x: the anchor term sees 0.2².
    let mut c = Case::new(&fx);
    let r = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 0.2);
    c.sim[1]
        .link_pose
        .iter_mut()
        .for_each(|p| p.rotation = r * p.rotation);
    assert_relative_eq!(
        c.eval("motion_global_anchor_ori_exp", json!({"std": 0.4}))[1],
        (-0.04f64 / 0.16).exp(),
        epsilon = 1e-9
    );
    assert_relative_eq!(
        c.eval("motion_body_ori_exp", json!({"std": 0.4}))[1],
        (-0.04f64 / 0.16).exp(),
        epsilon = 1e-9
    );
}

#[test]
fn interaction_reward_hand_values() {
    let p = Interaction {
        sigma_iw: 0.1,
        sigma_int: 2.0,
        d_min: 0.03,
    };
    let v = |x: f64| Vector3::new(x, 0.0, 0.0);
    // One pair: Δsim = 1, Δref = 0.5 → E = ½·0.5/1 + ½·0.5/0.5 = 0.75.
    let r = interaction_reward([&[v(1.0)], &[v(0.0)]], [&[v(0.5)], &[v(0.0)]], &p);
    assert_relative_eq!(r, (-2.0f64 * 0.75).exp(), epsilon = 1e-12);
    // Two pairs with reference distances 0.1 and 0.3: softmax weights e^-1, e^-3.
    let sim0 = [v(0.1), v(0.5)];
    let ref0 = [v(0.1), v(0.3)];
    let e1 = 0.0;
    let e2 = 0.5 * 0.2 / 0.5 + 0.5 * 0.2 / 0.3;
    let (w1, w2) = ((-1.0f64).exp(), (-3.0f64).exp());
    let want = (-2.0 * (w1 * e1 + w2 * e2) / (w1 + w2)).exp();
    assert_relative_eq!(
        interaction_reward([&sim0, &[v(0.0)]], [&ref0, &[v(0.0)]], &p),
        want,
        epsilon = 1e-12
    );
    // Touching keypoints use the d_min guard instead of dividing by zero.
    let r = interaction_reward([&[v(0.0)], &[v(0.0)]], [&[v(0.02)], &[v(0.0)]], &p);
    assert_relative_eq!(
        r,
        (-2.0f64 * (0.5 * 0.02 / 0.03 + 0.5 * 0.02 / 0.03)).exp(),
        epsilon = 1e-12
    );
}

#[test]
fn interaction_term_zero_offsets_and_agent_swap() {
    let fx = fixture();
    let mut c = Case::new(&fx);
    let v = c.eval("interaction_exp", json!({}));
    assert_relative_eq!(v[0], 1.0, epsilon = 1e-12);
    assert_eq!(v[0], v[1], "team term");
    // Perturb agent 0's hands; the reward with the agents swapped is the same.
    let kps = Robot::h1().keypoints().clone();
    let h = kps.index("left_hand_link").expect("hand");
    c.sim[0].keypoints[h] += Vector3::new(0.05, 0.1, 0.0);
    c.sim[1].keypoints[h] += Vector3::new(0.0, -0.1, 0.02);
    let p = Interaction::default();
    let idx = &fx.sets.interaction;
    let pick = |pts: &[Vector3<f64>]| idx.iter().map(|&i| pts[i]).collect::<Vec<_>>();
    let (s0, s1) = (pick(&c.sim[0].keypoints), pick(&c.sim[1].keypoints));
    let (r0, r1) = (pick(&fx.frames[0].keypoints), pick(&fx.frames[1].keypoints));
    let a = interaction_reward([&s0, &s1], [&r0, &r1], &p);
    let b = interaction_reward([&s1, &s0], [&r1, &r0], &p);
    assert!(a < 1.0);
    assert_relative_eq!(a, b, epsilon = 1e-12);
    assert_relative_eq!(c.eval("interaction_exp", json!({}))[0], a, epsilon = 1e-12);
}

#[test]
fn contact_reward_and_penalty() {
    let (f_min, f_max, k, r_max) = (10.0, 200.0, 0.5, 2.0);
    assert_eq!(expected_contact_reward(50.0, f_min, f_max, k, r_max), 2.0);
    assert_eq!(expected_contact_reward(10.0, f_min, f_max, k, r_max), 2.0);
    assert_relative_eq!(
        expected_contact_reward(0.0, f_min, f_max, k, r_max),
        2.0 / (1.0 + 5.0f64.exp())
    );
    assert_relative_eq!(
        expected_contact_reward(9.999_999, f_min, f_max, k, r_max),
        1.0,
        epsilon = 1e-6
    );
    assert_relative_eq!(
        expected_contact_reward(210.0, f_min, f_max, k, r_max),
        2.0 / (1.0 + 5.0f64.exp())
    );
    assert_relative_eq!(unexpected_contact_penalty(15.0, 15.0, 0.5), 0.5);
    assert_relative_eq!(
        unexpected_contact_penalty(0.0, 15.0, 0.5),
        1.0 / (1.0 + 7.5f64.exp())
    );

    let fx = fixture();
    let mut c = Case::new(&fx);
    let nf = fx.sets.non_foot.len() as f64;
    // No expected contacts: zero reward; the penalty is the zero-force baseline on every link.
    assert_eq!(c.eval("contact_expected", json!({})), [0.0, 0.0]);
    let base = 1.0 / (1.0 + 7.5f64.exp());
    assert_relative_eq!(
        c.eval("contact_unexpected", json!({}))[0],
        2.0 * nf * base,
        epsilon = 1e-12
    );
    // Agent 0's elbow expects contact and feels 50 N; agent 1's feels 0 N and expects none.
    let elbow = Robot::h1()
        .model
        .link_index("left_elbow_link")
        .expect("elbow");
    c.masks[0][elbow] = true;
    c.robot[0][elbow] = Vector3::new(0.0, 30.0, 40.0);
    c.robot[1][elbow] = Vector3::new(0.0, 0.0, 15.0);
    let r = c.eval(
        "contact_expected",
        json!({"f_min": 10.0, "f_max": 200.0, "kappa": 0.5, "r_max": 1.0}),
    );
    assert_eq!(r, [1.0, 1.0], "team term: one link in band");
    let p = c.eval("contact_unexpected", json!({"tau": 15.0, "kappa": 0.5}));
    assert_relative_eq!(p[0], (2.0 * nf - 2.0) * base + 0.5, epsilon = 1e-12);
    // Feet are not counted.
    let foot = fx.sets.feet[0];
    c.robot[0][foot] = Vector3::new(0.0, 0.0, 500.0);
    assert_relative_eq!(
        c.eval("contact_unexpected", json!({}))[0],
        p[0],
        epsilon = 1e-12
    );
}

#[test]
fn regularizers_match_hand_values() {
    let fx = fixture();
    let mut c = Case::new(&fx);
    let n = fx.q0.len() as f64;
    c.action.iter_mut().for_each(|a| *a = 0.3);
    c.last.iter_mut().for_each(|a| *a = 0.2);
    assert_relative_eq!(
        c.eval("action_rate_l2", json!({}))[0],
        n * 0.01,
        epsilon = 1e-12
    );
    assert_relative_eq!(
        c.eval("action_rate_l2", json!({"joints": "upper"}))[0],
        9.0 * 0.01,
        epsilon = 1e-12
    );
    c.torques.iter_mut().for_each(|t| *t = 2.0);
    assert_relative_eq!(c.eval("joint_torques_l2", json!({}))[0], n * 4.0);
    let knee = Robot::h1()
        .model
        .dof_index("left_knee_joint")
        .expect("knee");
    let (lo, hi) = (fx.limits.lower[knee], fx.limits.upper[knee]);
    c.sim[0].q[knee] = hi + 0.05;
    assert_relative_eq!(
        c.eval("joint_pos_limits", json!({"soft_ratio": 1.0}))[0],
        0.05,
        epsilon = 1e-12
    );
    let soft_hi = (lo + hi) / 2.0 + (hi - lo) / 2.0 * 0.9;
    assert_relative_eq!(
        c.eval("joint_pos_limits", json!({"soft_ratio": 0.9}))[0],
        hi + 0.05 - soft_hi,
        epsilon = 1e-12
    );
    assert_eq!(c.eval("joint_pos_limits", json!({}))[1], 0.0);
    c.terminated = [true, false];
    assert_eq!(c.eval("termination", json!({})), [1.0, 0.0]);
    let knee_link = Robot::h1()
        .model
        .link_index("left_knee_link")
        .expect("link");
    c.ground[1][knee_link] = Vector3::new(0.0, 0.0, 5.0);
    assert_eq!(c.eval("undesired_contacts", json!({})), [0.0, 1.0]);
}

#[test]
fn bad_reward_specs_name_the_key() {
    let build = |f: &str, p: serde_json::Value| {
        build_terms([(&"r".to_string(), &Some(RewardTermSpec::new(f, 1.0, p)))])
    };
    let err = build("nope", json!({}))
        .expect_err("unknown fn")
        .to_string();
    assert!(
        err.contains("rewards.r.fn") && err.contains("interaction_exp"),
        "{err}"
    );
    let err = build("interaction_exp", json!({"sigma": 1.0}))
        .expect_err("unknown param")
        .to_string();
    assert!(err.contains("rewards.r") && err.contains("sigma"), "{err}");
    let err = build("interaction_exp", json!({"sigma_iw": -1.0}))
        .expect_err("negative")
        .to_string();
    assert!(err.contains("sigma_iw"), "{err}");
    assert!(build("interaction_exp", json!({})).expect("ok").len() == 1);
    let zero = Some(RewardTermSpec::new("interaction_exp", 0.0, json!({})));
    assert!(
        build_terms([(&"r".to_string(), &zero)])
            .expect("ok")
            .is_empty(),
        "weight 0 disables"
    );
    assert!(
        build_terms([(&"r".to_string(), &None)])
            .expect("ok")
            .is_empty(),
        "null disables"
    );
}

#[test]
fn curriculum_rule() {
    assert_eq!(gain(0.5), 1.0);
    assert_eq!(gain(1.0), 1.0);
    assert_relative_eq!(gain(4.0), 0.5);
    let mut c = Curriculum::new(CurriculumConfig {
        proficiency: 0.5,
        min_tracking_scale: 0.2,
        max_interaction_scale: 3.0,
        ..Default::default()
    });
    // k̄ = 0.4 → s = 0.8 < 1: nothing changes.
    let st = c.update(Some(0.4), None);
    assert_relative_eq!(st.s, 0.8);
    assert_eq!(
        (st.alpha, c.tracking_scale, c.interaction_scale),
        (1.0, 1.0, 1.0)
    );
    // k̄ = 1.0 → s = 2: α = 1/√2, compounding, then clamped.
    let st = c.update(Some(1.0), None);
    assert_relative_eq!(st.alpha, 0.5f64.sqrt());
    assert_relative_eq!(c.tracking_scale, 0.5f64.sqrt());
    assert_relative_eq!(c.interaction_scale, 2.0f64.sqrt());
    c.update(Some(1.0), None);
    assert_relative_eq!(c.tracking_scale, 0.5, epsilon = 1e-12);
    assert_relative_eq!(c.interaction_scale, 2.0, epsilon = 1e-12);
    for _ in 0..10 {
        c.update(Some(1.0), None);
    }
    assert_eq!((c.tracking_scale, c.interaction_scale), (0.2, 3.0));
    assert_eq!(c.scale(RewardGroup::Contact), 3.0);
    assert_eq!(c.scale(RewardGroup::Regularization), 1.0);
    let before = c.clone();
    assert!(c.update(None, None).s.is_nan());
    assert_eq!(
        (c.tracking_scale, c.interaction_scale),
        (before.tracking_scale, before.interaction_scale),
        "no data: the scales stay"
    );
    // The update still counts: it closed an iteration (the solo phase ends on the count).
    assert_eq!(c.updates, before.updates + 1);
    assert_eq!(c.updates, 14);
    let mut off = Curriculum::new(CurriculumConfig {
        enabled: false,
        ..Default::default()
    });
    off.update(Some(1.0), None);
    assert_eq!(off.tracking_scale, 1.0);
}

#[test]
fn the_fall_gate_holds_the_scales_while_the_pair_falls() {
    let mut c = Curriculum::new(CurriculumConfig {
        proficiency: 0.5,
        max_fall_share: Some(0.1),
        ..Default::default()
    });
    // s = 2 would move the scales by 1/√2; 3 falls in 10 episodes (0.3 > 0.1) holds them.
    let st = c.update(Some(1.0), Some(0.3));
    assert_eq!((st.alpha, st.fall_share), (1.0, 0.3));
    assert_eq!((c.tracking_scale, c.interaction_scale), (1.0, 1.0));
    // At the threshold the rule applies as without the gate; no finished episode does not hold.
    let st = c.update(Some(1.0), Some(0.1));
    assert_relative_eq!(st.alpha, 0.5f64.sqrt());
    let st = c.update(Some(1.0), None);
    assert_relative_eq!(st.alpha, 0.5f64.sqrt());
    assert!(st.fall_share.is_nan());
    assert_relative_eq!(c.interaction_scale, 2.0, epsilon = 1e-12);
    let bad = CurriculumConfig {
        max_fall_share: Some(1.5),
        ..Default::default()
    };
    let err = bad.validate().expect_err("above 1");
    assert!(err.to_string().contains("max_fall_share"), "{err}");
}

#[test]
fn terminations_fire_on_their_thresholds() {
    let fx = fixture();
    let cfg = TerminationConfig {
        mean_body_distance: Some(0.5),
        ..Default::default()
    };
    let mut c = Case::new(&fx);
    assert_eq!(cfg.check(&c.agent(0)), None);
    // Robot–robot force never terminates.
    c.robot[0]
        .iter_mut()
        .for_each(|f| *f = Vector3::new(0.0, 0.0, 1000.0));
    assert_eq!(cfg.check(&c.agent(0)), None);
    let knee = Robot::h1()
        .model
        .link_index("left_knee_link")
        .expect("knee");
    c.ground[0][knee] = Vector3::new(0.0, 0.0, 2.0);
    assert_eq!(
        cfg.check(&c.agent(0)),
        Some(TerminationReason::GroundContact)
    );
    // Feet on the ground are fine.
    let mut c = Case::new(&fx);
    c.ground[0][fx.sets.feet[0]] = Vector3::new(0.0, 0.0, 400.0);
    assert_eq!(cfg.check(&c.agent(0)), None);
    shift(&mut c.sim[0], Vector3::new(0.0, 0.0, -0.26));
    assert_eq!(
        cfg.check(&c.agent(0)),
        Some(TerminationReason::AnchorHeight)
    );
    let mut c = Case::new(&fx);
    shift(&mut c.sim[1], Vector3::new(0.6, 0.0, 0.0));
    assert_eq!(
        cfg.check(&c.agent(1)),
        Some(TerminationReason::BodyDistance)
    );
    let mut c = Case::new(&fx);
    let a = fx.sets.anchor;
    // Tilt the anchor 90°: g_z goes from −1 to 0, error 1 > 0.8.
    c.sim[0].link_pose[a].rotation =
        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), std::f64::consts::FRAC_PI_2);
    assert_eq!(
        cfg.check(&c.agent(0)),
        Some(TerminationReason::AnchorOrientation)
    );
}
