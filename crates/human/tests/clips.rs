//! Clip editing, file formats and the Inter-X conversion.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use interplay_human::clip::TwoPersonClip;
use interplay_human::library::{self, generate};
use interplay_human::loaders::{amass::load_amass, clip_npz, interx};
use interplay_human::npz::NpzOut;
use interplay_human::skeleton::mirror_joint;
use interplay_human::{BodyModel, BuiltinBody, HumanError};
use nalgebra::{Rotation3, Vector3};
use std::path::Path;

fn short(category: usize) -> TwoPersonClip {
    generate(3, category, 1, Some(1.0)).unwrap()
}

#[test]
fn clip_npz_round_trip_and_errors() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("clip.npz");
    let clip = short(1);
    clip_npz::save_clip(&clip, &path).unwrap();
    assert_eq!(clip_npz::load_clip(&path).unwrap(), clip);
    let mut z = NpzOut::new();
    z.utf8(
        "meta",
        r#"{"schema":"interplay.clip/1","name":"x","category":"c","source":"s"}"#,
    );
    z.f64("fps", &[], vec![30.0]).unwrap();
    z.f64("p0_root_orient", &[2, 3], vec![0.0; 6]).unwrap();
    z.write(&path).unwrap();
    let err = clip_npz::load_clip(&path).unwrap_err();
    assert!(
        matches!(&err, HumanError::MissingKey { key, .. } if key == "p0_pose_body"),
        "{err}"
    );
}

#[test]
fn library_is_deterministic_and_sized() {
    assert_eq!(
        generate(5, 3, 2, Some(1.0)).unwrap(),
        generate(5, 3, 2, Some(1.0)).unwrap()
    );
    assert_ne!(
        generate(5, 3, 2, Some(1.0)).unwrap(),
        generate(6, 3, 2, Some(1.0)).unwrap()
    );
    let names = library::clip_names(library::DEFAULT_VARIANTS);
    assert!(names.len() >= 50);
    assert_eq!(library::parse_name("pat_on_back_04"), Some((7, 4)));
    let clip = library::by_name("handshake_02").unwrap();
    assert!(
        (3.0..=8.0).contains(&clip.duration()),
        "{}",
        clip.duration()
    );
    assert_eq!(clip.fps, 30.0);
    assert!(library::by_name("nope_01").is_err());
}

#[test]
fn resample_and_crop() {
    let clip = short(5);
    let up = clip.resample(60.0).unwrap();
    assert_eq!(up.num_frames(), 2 * clip.num_frames() - 1);
    let mid = interplay_human::clip::interpolate(
        &clip.persons[0].frames[0],
        &clip.persons[0].frames[1],
        0.5,
    );
    assert!((up.persons[0].frames[1].trans - mid.trans).norm() < 1e-12);
    let a = Vector3::new(0.0, 0.0, 1.0);
    let s = interplay_human::rotation::slerp(&Vector3::zeros(), &a, 0.5);
    assert!((s - Vector3::new(0.0, 0.0, 0.5)).norm() < 1e-12);
    let back = up.resample(30.0).unwrap();
    for (x, y) in back.persons[1].frames.iter().zip(&clip.persons[1].frames) {
        assert!((x.trans - y.trans).norm() < 1e-9 && (x.body[3] - y.body[3]).norm() < 1e-9);
    }
    let c = clip.crop(5, 10).unwrap();
    assert_eq!(c.num_frames(), 5);
    assert_eq!(c.persons[0].frames[0], clip.persons[0].frames[5]);
    assert!(clip.crop(10, 5).is_err());
}

#[test]
fn mirror_reflects_joints_and_is_an_involution() {
    let body = BuiltinBody::shared();
    let mut clip = short(1);
    for p in &mut clip.persons {
        p.betas = vec![0.0; 8];
    }
    let m = clip.mirror(body);
    let mm = m.mirror(body);
    for (a, b) in mm.persons[0].frames.iter().zip(&clip.persons[0].frames) {
        assert!((a.trans - b.trans).norm() < 1e-9);
        for j in 0..21 {
            assert!(
                (Rotation3::from_scaled_axis(a.body[j]).matrix()
                    - Rotation3::from_scaled_axis(b.body[j]).matrix())
                .norm()
                    < 1e-9
            );
        }
    }
    let t = clip.num_frames() / 2;
    let orig = body.skin(&[], &clip.persons[0].frames[t]).joints;
    let mirr = body.skin(&[], &m.persons[0].frames[t]).joints;
    for j in 0..22 {
        let o = orig[mirror_joint(j)];
        let want = Vector3::new(o.x, -o.y, o.z);
        assert!(
            (mirr[j] - want).norm() < 1e-6,
            "joint {j}: {:?} vs {want:?}",
            mirr[j]
        );
    }
}

fn write_interx_person(path: &Path, trans: [f64; 3], frames: usize) {
    let mut z = NpzOut::new();
    z.f64("root_orient", &[frames, 3], vec![0.0; frames * 3])
        .unwrap();
    let mut body = vec![0.0; frames * 63];
    body[3 * 3] = 0.4; // knee bend on joint 4 (pose_body index 3)
    z.f64("pose_body", &[frames, 63], body).unwrap();
    z.f64(
        "trans",
        &[frames, 3],
        (0..frames).flat_map(|_| trans).collect(),
    )
    .unwrap();
    z.f64("betas", &[1, 8], vec![0.0; 8]).unwrap();
    z.write(path).unwrap();
}

#[test]
fn interx_sequence_converts_to_z_up_with_pivot_correction() {
    let dir = tempfile::tempdir().unwrap();
    let seq = dir.path().join("G001T000A001R000");
    std::fs::create_dir(&seq).unwrap();
    write_interx_person(&seq.join("P1.npz"), [0.5, 0.9, 0.2], 9);
    write_interx_person(&seq.join("P2.npz"), [-0.5, 0.9, 0.2], 9);
    let body = BuiltinBody::shared();
    // A body whose rest pelvis is off the origin exercises the pivot correction.
    let mut lbs = body.lbs().clone();
    let j0 = Vector3::new(0.1, -0.3, 0.05);
    lbs.v_template.iter_mut().for_each(|v| *v += j0);
    struct Shifted(interplay_human::lbs::LbsModel);
    impl BodyModel for Shifted {
        fn name(&self) -> &str {
            "shifted"
        }
        fn lbs(&self) -> &interplay_human::lbs::LbsModel {
            &self.0
        }
    }
    let shifted = Shifted(lbs);
    let raw = interx::load_person(&seq.join("P1.npz")).unwrap();
    let clip = interx::load_sequence(&seq, &shifted, None).unwrap();
    assert_eq!(clip.category, "Handshake");
    assert_eq!(clip.fps, 120.0);
    let f = &clip.persons[0].frames[0];
    // Hand computation: R = Rx(90°) maps (x, y, z) → (x, −z, y); trans' = R(trans + J0) − J0.
    assert!((f.root_orient - Vector3::new(std::f64::consts::FRAC_PI_2, 0.0, 0.0)).norm() < 1e-12);
    assert!(
        (f.trans - Vector3::new(0.5, 0.05, 0.55)).norm() < 1e-9,
        "{:?}",
        f.trans
    );
    // Independent check: the z-up mesh is the y-up mesh rotated by R.
    let r = Rotation3::from_scaled_axis(Vector3::new(std::f64::consts::FRAC_PI_2, 0.0, 0.0));
    let up = shifted.skin(&[], &raw.frames[0]).vertices;
    let z = shifted.skin(&[], f).vertices;
    let err = up
        .iter()
        .zip(&z)
        .map(|(a, b)| (r * a - b).norm())
        .fold(0.0, f64::max);
    assert!(err < 1e-9, "max vertex error {err}");
    let down = interx::load_sequence(&seq, &shifted, Some(30.0)).unwrap();
    assert_eq!(down.num_frames(), 3);
    assert_eq!(interx::category_of("G059T002A039R001"), Some("Fly kiss"));
    assert_eq!(interx::CATEGORIES.len(), 40);
    let err = interx::load_sequence(dir.path(), body, None).unwrap_err();
    assert!(err.to_string().contains("Inter-X id"), "{err}");
}

#[test]
fn amass_npz_loads_both_layouts() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("walk.npz");
    let mut z = NpzOut::new();
    let poses: Vec<f64> = (0..4 * 156).map(|i| (i % 156) as f64 * 1e-3).collect();
    z.f64("poses", &[4, 156], poses).unwrap();
    z.f64("trans", &[4, 3], vec![0.0; 12]).unwrap();
    z.f64("betas", &[16], vec![0.0; 16]).unwrap();
    z.f64("mocap_framerate", &[], vec![120.0]).unwrap();
    z.write(&path).unwrap();
    let m = load_amass(&path).unwrap();
    assert_eq!(m.fps, 120.0);
    assert_eq!(m.person.frames.len(), 4);
    assert!((m.person.frames[2].root_orient - Vector3::new(0.0, 0.001, 0.002)).norm() < 1e-12);
    assert!((m.person.frames[0].body[0] - Vector3::new(0.003, 0.004, 0.005)).norm() < 1e-12);
    let mut z = NpzOut::new();
    z.f64("trans", &[4, 3], vec![0.0; 12]).unwrap();
    z.f64("mocap_framerate", &[], vec![60.0]).unwrap();
    z.write(&path).unwrap();
    let err = load_amass(&path).unwrap_err();
    assert!(
        matches!(&err, HumanError::MissingKey { key, .. } if key == "poses"),
        "{err}"
    );
}
