//! A retargeting method defined outside the crate, registered at run time and then used by
//! name like a built-in one: parsing, the clip pipeline, its files and their provenance
//! (`docs/extending.md`).

use interplay_human::npz::NpzIn;
use interplay_retarget::pipeline::{PipelineOptions, run, select_clips};
use interplay_retarget::reference::read_provenance;
use interplay_retarget::{
    Method, MethodKind, PairResult, PreparedClip, Result, RetargetContext, RetargetParams,
    Retargeter, register_retarget_method, retargeter,
};

const HOLD: Method = Method::new("test_hold_first_frame");

/// A static baseline: the direct copy's first frame, held for the whole clip.
struct HoldFirstFrame {
    params: RetargetParams,
}

impl Retargeter for HoldFirstFrame {
    fn method(&self) -> Method {
        HOLD
    }
    fn retarget_pair(&self, ctx: &RetargetContext, clip: &PreparedClip) -> Result<PairResult> {
        let mut result = retargeter(Method::DIRECT_COPY, &self.params)?.retarget_pair(ctx, clip)?;
        // Person `a` becomes `ctx.robot(a)` (a mixed pair has two robots).
        for (a, m) in result.motions.iter_mut().enumerate() {
            let dof = ctx.robot(a).model.dof();
            let first = m.q_at(0, dof).to_vec();
            let (pos, rot) = (m.root_pos[0], m.root_rot[0]);
            m.q.chunks_mut(dof).for_each(|q| q.copy_from_slice(&first));
            m.root_pos.fill(pos);
            m.root_rot.fill(rot);
        }
        result.method = HOLD;
        Ok(result)
    }
}

#[test]
fn a_method_from_outside_the_crate_runs_through_the_pipeline() {
    assert!(
        Method::parse(HOLD.name()).is_err(),
        "unknown before registration"
    );
    register_retarget_method(MethodKind {
        method: HOLD,
        create: |params| {
            Box::new(HoldFirstFrame {
                params: params.clone(),
            })
        },
    });
    assert_eq!(Method::parse(HOLD.name()).expect("registered"), HOLD);
    let from_yaml: Method =
        serde_json::from_value(serde_json::json!(HOLD.name())).expect("files name it");
    assert_eq!(from_yaml, HOLD);
    assert_eq!(
        Method::all().last(),
        Some(&HOLD),
        "listed after the built-in ones"
    );

    let ctx = RetargetContext::h1_builtin();
    let dir = tempfile::tempdir().expect("tempdir");
    let opts = PipelineOptions {
        methods: vec![HOLD],
        params: RetargetParams::quick(),
        out_dir: dir.path().to_path_buf(),
        progress: false,
        max_frames: Some(12),
    };
    let outputs = run(&ctx, select_clips("handshake_00"), &opts);
    let out = outputs[0].result.as_ref().expect("retargeted");
    assert_eq!(
        read_provenance(&out.npz).expect("provenance")["method"],
        HOLD.name()
    );
    let mut npz = NpzIn::open(&out.npz).expect("open");
    let q = npz.f64("joint_pos").expect("joint_pos");
    assert_eq!(q.shape(), &[2, 12, 19]);
    for agent in 0..2 {
        for t in 1..12 {
            for j in 0..19 {
                assert_eq!(
                    q[[agent, t, j]],
                    q[[agent, 0, j]],
                    "agent {agent} frame {t}"
                );
            }
        }
    }
}
