//! Retargeting one clip onto two different robots: person 0 becomes an H1, person 1 a G1.
//! Each person is shaped and fitted as its own robot, the contact-aware steps work across
//! the two bodies, and the npz keeps each robot's arrays under its agent's name.

use std::sync::Arc;

use interplay_human::npz::NpzIn;
use interplay_human::{BodyModel, BuiltinBody};
use interplay_retarget::pipeline::{PipelineOptions, input_hash, run, select_clips};
use interplay_retarget::reference::read_provenance;
use interplay_retarget::{Method, PreparedClip, RetargetContext, RetargetParams, retargeter};
use interplay_robot::Robot;

fn body() -> Arc<dyn BodyModel + Send + Sync> {
    Arc::new(BuiltinBody::shared().clone())
}

fn g1() -> Robot {
    Robot::builtin("g1").expect("built-in G1")
}

fn params() -> RetargetParams {
    let mut p = RetargetParams::quick();
    p.motion_fit.iterations = 40;
    p
}

/// 20 frames of `handshake_00` from just before the hands first touch.
fn clip(ctx: &RetargetContext) -> PreparedClip {
    let (_, clip) = select_clips("handshake_00").remove(0);
    let clip = clip.expect("clip");
    let eps = params().contact_eps;
    let touch = ctx
        .detect_contacts(&clip, eps)
        .iter()
        .position(|c| !c.is_empty())
        .expect("the hands touch");
    let start = touch.saturating_sub(5);
    let window = clip.crop(start, start + 20).expect("crop");
    PreparedClip::new(ctx, window, eps).expect("prepared")
}

#[test]
fn each_person_is_fitted_as_its_own_robot() {
    let mixed = RetargetContext::with_robots([Robot::h1(), g1()], body());
    let h1s = RetargetContext::new(Robot::h1(), body());
    let g1s = RetargetContext::new(g1(), body());
    assert!(!mixed.same_robot() && h1s.same_robot());
    let prepared = clip(&mixed);
    let phc = retargeter(Method::PHC, &params()).expect("phc");
    let pair = phc.retarget_pair(&mixed, &prepared).expect("mixed pair");
    assert_eq!(pair.motions[0].q.len(), 20 * 19);
    assert_eq!(pair.motions[1].q.len(), 20 * 29);
    // Single PHC fits each person alone: the mixed pair's H1 is the H1 pair's person 0 and
    // its G1 is the G1 pair's person 1, bit for bit.
    let h1_pair = phc.retarget_pair(&h1s, &clip(&h1s)).expect("H1 pair");
    let g1_pair = phc.retarget_pair(&g1s, &clip(&g1s)).expect("G1 pair");
    assert_eq!(pair.motions[0].q, h1_pair.motions[0].q);
    assert_eq!(pair.motions[0].root_pos, h1_pair.motions[0].root_pos);
    assert_eq!(pair.motions[1].q, g1_pair.motions[1].q);
    assert_eq!(pair.targets[1], g1_pair.targets[1]);
    // The G1 is shorter than the H1: its shape fit puts its pelvis lower.
    let z = |m: &interplay_robot::RobotMotion| m.root_pos[0].z;
    assert!(z(&pair.motions[1]) < z(&pair.motions[0]) - 0.1);
    // The inputs of a mixed pair hash differently from either robot's pair.
    let c = &prepared.clip;
    let hash = |ctx: &RetargetContext| input_hash(ctx, Method::PHC, &params(), c);
    assert_ne!(hash(&mixed), hash(&h1s));
    assert_ne!(hash(&mixed), hash(&g1s));
}

#[test]
fn contact_aware_methods_run_across_two_bodies() {
    let ctx = RetargetContext::with_robots([Robot::h1(), g1()], body());
    let prepared = clip(&ctx);
    assert!(
        prepared.contacts.iter().any(|c| !c.is_empty()),
        "a handshake has contacts"
    );
    for method in [Method::PHC_IC, Method::HARMANOID, Method::DIRECT_COPY] {
        let pair = retargeter(method, &params())
            .expect("method")
            .retarget_pair(&ctx, &prepared)
            .unwrap_or_else(|e| panic!("{method}: {e}"));
        assert_eq!(pair.motions[0].q.len(), 20 * 19, "{method}");
        assert_eq!(pair.motions[1].q.len(), 20 * 29, "{method}");
        let finite = pair
            .motions
            .iter()
            .all(|m| m.q.iter().all(|v| v.is_finite()));
        assert!(finite, "{method}");
    }
}

#[test]
fn a_mixed_pair_npz_keeps_each_robots_arrays_under_its_agent() {
    let ctx = RetargetContext::with_robots([Robot::h1(), g1()], body());
    let dir = tempfile::tempdir().expect("tempdir");
    let opts = PipelineOptions {
        methods: vec![Method::HARMANOID],
        params: params(),
        out_dir: dir.path().to_path_buf(),
        progress: false,
        max_frames: Some(20),
    };
    let prepared = clip(&ctx);
    let outcomes = run(&ctx, vec![("window".into(), Ok(prepared.clip))], &opts);
    let out = outcomes[0].result.as_ref().expect("retargeted");
    let report = &out.report;
    assert!(report.keypoint_error_mm.is_finite() && report.contact_frames > 0);
    let mut npz = NpzIn::open(&out.npz).expect("open");
    let robots: Vec<String> =
        serde_json::from_str(&npz.utf8("robot_names").expect("robot names")).expect("json");
    assert_eq!(robots, ["h1", "g1"]);
    assert!(!npz.has("joint_pos"), "no stacked arrays in a mixed pair");
    for (agent, robot) in [("humanoid_0", Robot::h1()), ("humanoid_1", g1())] {
        let names: Vec<String> =
            serde_json::from_str(&npz.utf8(&format!("{agent}/joint_names")).expect("names"))
                .expect("json");
        assert_eq!(names, robot.model.dof_names());
        let (j, l, k) = (
            robot.model.dof(),
            robot.model.links.len(),
            robot.keypoints().len(),
        );
        let mut shape = |key: &str| {
            npz.f64(&format!("{agent}/{key}"))
                .expect(key)
                .shape()
                .to_vec()
        };
        assert_eq!(shape("joint_pos"), [20, j]);
        assert_eq!(shape("body_quat_w"), [20, l, 4]);
        assert_eq!(shape("keypoints_w"), [20, k, 3]);
        assert_eq!(shape("contact_mask"), [20, l]);
    }
    let provenance = read_provenance(&out.npz).expect("provenance");
    assert_eq!(provenance["robot"], serde_json::json!(["h1", "g1"]));
}
