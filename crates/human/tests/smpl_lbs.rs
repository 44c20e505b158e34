//! SMPL-format loading and LBS on tiny synthetic model files, against hand-computed values.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use interplay_human::npz::NpzOut;
use interplay_human::smpl::{ModelKind, write_smpl_npz};
use interplay_human::{BodyModel, BodyPose, BuiltinBody, HumanError, SmplModel};
use nalgebra::Vector3;
use std::f64::consts::FRAC_PI_2;
use std::path::Path;

const SMPL_PARENTS: [i64; 24] = [
    -1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19, 20, 21,
];

/// Three vertices; J0 = v0, J1 = v1, other joints = v0; v2 half on joints 0 and 1; one shape
/// direction (+x on v1); one pose corrective (x of v2 by (R1 − I)[0][0]).
fn tiny_model(path: &Path, v0: [f64; 3], skip: Option<&str>, nan: bool) {
    let nj = 24;
    let mut z = NpzOut::new();
    let mut vt = vec![v0[0], v0[1], v0[2], 1.0, 0.0, 0.0, 1.0, 1.0, 0.0];
    if nan {
        vt[4] = f64::NAN;
    }
    let mut sd = vec![0.0; 9];
    sd[3] = 1.0;
    let mut pd = vec![0.0; 3 * 3 * 207];
    pd[(2 * 3) * 207] = 0.1;
    let mut jr = vec![0.0; nj * 3];
    for j in 0..nj {
        jr[j * 3 + usize::from(j == 1)] = 1.0;
    }
    let mut w = vec![0.0; 3 * nj];
    w[0] = 1.0;
    w[nj + 1] = 1.0;
    w[2 * nj] = 0.5;
    w[2 * nj + 1] = 0.5;
    let mut kin: Vec<i64> = SMPL_PARENTS
        .iter()
        .map(|&p| if p < 0 { 4294967295 } else { p })
        .collect();
    kin.extend(0..nj as i64);
    type Add = Box<dyn Fn(&mut NpzOut)>;
    let entries: Vec<(&str, Add)> = vec![
        (
            "v_template",
            Box::new(move |z: &mut NpzOut| z.f64("v_template", &[3, 3], vt.clone()).unwrap()),
        ),
        (
            "shapedirs",
            Box::new(move |z: &mut NpzOut| z.f64("shapedirs", &[3, 3, 1], sd.clone()).unwrap()),
        ),
        (
            "posedirs",
            Box::new(move |z: &mut NpzOut| z.f32("posedirs", &[3, 3, 207], &pd).unwrap()),
        ),
        (
            "J_regressor",
            Box::new(move |z: &mut NpzOut| z.f64("J_regressor", &[nj, 3], jr.clone()).unwrap()),
        ),
        (
            "weights",
            Box::new(move |z: &mut NpzOut| z.f64("weights", &[3, nj], w.clone()).unwrap()),
        ),
        (
            "kintree_table",
            Box::new(move |z: &mut NpzOut| z.i64("kintree_table", &[2, nj], kin.clone()).unwrap()),
        ),
        (
            "f",
            Box::new(|z: &mut NpzOut| z.i64("f", &[1, 3], vec![0, 1, 2]).unwrap()),
        ),
    ];
    for (key, add) in entries {
        if Some(key) != skip {
            add(&mut z);
        }
    }
    z.write(path).unwrap();
}

fn rz90() -> Vector3<f64> {
    Vector3::new(0.0, 0.0, FRAC_PI_2)
}

#[test]
fn lbs_matches_hand_computed_vertices() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("tiny.npz");
    tiny_model(&path, [0.0; 3], None, false);
    let m = SmplModel::load(&path, None).unwrap();
    assert_eq!(m.kind(), ModelKind::Smpl);
    let mut pose = BodyPose::rest();
    pose.root_orient = rz90();
    pose.body[0] = rz90();
    pose.trans = Vector3::new(1.0, 2.0, 3.0);
    let s = m.skin(&[0.5], &pose);
    // Hand computation in the test's doc: v0 → (1,2,3), v1 → (1,3.5,3), v2 → (0.8,2.7,3).
    let want = [[1.0, 2.0, 3.0], [1.0, 3.5, 3.0], [0.8, 2.7, 3.0]];
    for (got, w) in s.vertices.iter().zip(want) {
        assert!((got - Vector3::from(w)).norm() < 1e-6, "{got:?} vs {w:?}");
    }
    assert!((s.joints[1] - Vector3::new(1.0, 3.5, 3.0)).norm() < 1e-6);
    assert!((m.rest_joints(&[0.5])[1] - Vector3::new(1.5, 0.0, 0.0)).norm() < 1e-12);
}

#[test]
fn loader_errors_name_file_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("broken.npz");
    tiny_model(&path, [0.0; 3], Some("weights"), false);
    let err = SmplModel::load(&path, None).unwrap_err();
    assert!(
        matches!(&err, HumanError::MissingKey { key, .. } if key == "weights"),
        "{err}"
    );
    assert!(err.to_string().contains("broken.npz"), "{err}");
    tiny_model(&path, [0.0; 3], None, true);
    let err = SmplModel::load(&path, None).unwrap_err();
    assert!(
        matches!(&err, HumanError::NonFinite { key, index: 4, .. } if key == "v_template"),
        "{err}"
    );
    let mut z = NpzOut::new();
    z.f64("v_template", &[3, 2], vec![0.0; 6]).unwrap();
    z.write(&path).unwrap();
    let err = SmplModel::load(&path, None).unwrap_err();
    assert!(
        matches!(&err, HumanError::BadArray { key, .. } if key == "v_template"),
        "{err}"
    );
    assert!(matches!(
        SmplModel::load(&dir.path().join("none.npz"), None),
        Err(HumanError::Io { .. })
    ));
}

#[test]
fn smplx_body_subset_folds_hand_joints_into_wrists() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("smplx.npz");
    let nj = 55;
    let mut parents: Vec<i64> = SMPL_PARENTS[..22].to_vec();
    parents.extend([15, 15, 15]);
    for (base, wrist) in [(25i64, 20i64), (40, 21)] {
        for finger in 0..5 {
            let first = base + 3 * finger;
            parents.extend([wrist, first, first + 1]);
        }
    }
    let nv = 2;
    let mut z = NpzOut::new();
    z.f64("v_template", &[nv, 3], vec![0.0, 0.0, 0.0, 1.0, 0.0, 0.0])
        .unwrap();
    z.f64("shapedirs", &[nv, 3, 20], vec![0.0; nv * 60])
        .unwrap();
    z.f32("posedirs", &[nv, 3, 9 * 54], &vec![0.0; nv * 3 * 486])
        .unwrap();
    let mut jr = vec![0.0; nj * nv];
    (0..nj).for_each(|j| jr[j * nv] = 1.0);
    z.f64("J_regressor", &[nj, nv], jr).unwrap();
    let mut w = vec![0.0; nv * nj];
    w[0] = 1.0;
    w[nj + 26] = 1.0; // vertex 1 on a left-hand finger joint
    z.f64("weights", &[nv, nj], w).unwrap();
    let mut kin: Vec<i64> = parents
        .iter()
        .map(|&p| if p < 0 { -1 } else { p })
        .collect();
    kin.extend(0..nj as i64);
    z.i64("kintree_table", &[2, nj], kin).unwrap();
    z.i64("f", &[1, 3], vec![0, 1, 1]).unwrap();
    z.write(&path).unwrap();
    let m = SmplModel::load(&path, None).unwrap();
    assert_eq!(m.kind(), ModelKind::SmplX);
    assert_eq!(m.lbs().num_joints(), 22);
    assert_eq!(m.num_betas(), 10);
    assert_eq!(m.lbs().weights[1], vec![(20, 1.0)]);
}

#[test]
fn builtin_body_round_trips_through_the_smpl_layout() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("builtin_smpl.npz");
    let body = BuiltinBody::shared();
    write_smpl_npz(body.lbs(), &path).unwrap();
    let loaded = SmplModel::load(&path, None).unwrap();
    assert_eq!(loaded.kind(), ModelKind::Smpl);
    assert_eq!(loaded.num_betas(), 8);
    let mut pose = BodyPose::rest();
    pose.root_orient = Vector3::new(0.3, -0.2, 1.0);
    pose.body[17] = Vector3::new(0.0, 1.0, 0.2);
    pose.body[3] = Vector3::new(0.8, 0.0, 0.0);
    pose.trans = Vector3::new(0.1, 0.2, 0.9);
    let betas = [0.5, -1.0, 0.3, 0.0, 1.0, 0.2, -0.4, 0.7];
    let (a, b) = (body.skin(&betas, &pose), loaded.skin(&betas, &pose));
    let err = a
        .vertices
        .iter()
        .zip(&b.vertices)
        .map(|(x, y)| (x - y).norm())
        .fold(0.0, f64::max);
    assert!(err < 1e-9, "max vertex difference {err}");
    assert_eq!(body.faces(), loaded.faces());
}
