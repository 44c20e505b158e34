//! The clip pipeline: outputs, npz schema, caching by input hash, per-clip errors.

use interplay_human::npz::NpzIn;
use interplay_retarget::pipeline::{PipelineOptions, run, select_clips};
use interplay_retarget::reference::read_provenance;
use interplay_retarget::{Method, RetargetContext, RetargetParams};

#[test]
fn runs_caches_and_reports_bad_clips() {
    let ctx = RetargetContext::h1_builtin();
    let dir = tempfile::tempdir().expect("tempdir");
    let mut params = RetargetParams::quick();
    params.motion_fit.iterations = 40;
    let opts = PipelineOptions {
        methods: vec![Method::DIRECT_COPY, Method::PHC],
        params,
        out_dir: dir.path().to_path_buf(),
        progress: false,
        max_frames: Some(20),
    };
    let clips = select_clips("handshake_00, no_such_clip_00");
    assert_eq!(clips.len(), 2);
    let first = run(&ctx, clips, &opts);
    let ok: Vec<_> = first.iter().filter(|o| o.result.is_ok()).collect();
    let bad: Vec<_> = first.iter().filter(|o| o.result.is_err()).collect();
    assert_eq!(ok.len(), 2, "{first:?}");
    assert_eq!(bad.len(), 1);
    assert!(bad[0].clip.contains("no_such_clip"));
    let out = ok[1].result.as_ref().expect("ok");
    assert!(!out.cached);
    // Schema: names, shapes, quaternion norms, provenance.
    let mut npz = NpzIn::open(&out.npz).expect("open");
    let joints: Vec<String> =
        serde_json::from_str(&npz.utf8("joint_names").expect("names")).expect("json");
    assert_eq!(
        joints,
        interplay_robot::H1_JOINT_NAMES.map(String::from).to_vec()
    );
    let q = npz.f64("body_quat_w").expect("quat");
    assert_eq!(q.shape(), &[2, 20, ctx.robot(0).model.links.len(), 4]);
    let jp = npz.f64("joint_pos").expect("jp");
    assert_eq!(jp.shape(), &[2, 20, 19]);
    for key in [
        "joint_vel",
        "root_pos_w",
        "root_quat_w",
        "body_pos_w",
        "body_lin_vel_w",
        "body_ang_vel_w",
        "keypoints_w",
        "contact_mask",
        "fps",
    ] {
        assert!(npz.has(key), "missing {key}");
    }
    let prov = read_provenance(&out.npz).expect("provenance");
    assert_eq!(prov["method"], "phc");
    assert_eq!(prov["clip"], "handshake_00");
    // Second run: served from the cache.
    let second = run(&ctx, select_clips("handshake_00"), &opts);
    assert!(
        second
            .iter()
            .all(|o| o.result.as_ref().is_ok_and(|r| r.cached)),
        "{second:?}"
    );
    // Changing a parameter invalidates the cache.
    let mut changed = opts.clone();
    changed.params.motion_fit.iterations = 41;
    changed.methods = vec![Method::PHC];
    let third = run(&ctx, select_clips("handshake_00"), &changed);
    assert!(
        third
            .iter()
            .all(|o| o.result.as_ref().is_ok_and(|r| !r.cached))
    );
}
