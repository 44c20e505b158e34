//! Hostile clip files (issue 18): the npz, clip and Inter-X loaders return typed errors,
//! never a panic or an abort. The property tests are bounded so they run in seconds in CI.

use std::io::Write;
use std::path::Path;

use interplay_human::BuiltinBody;
use interplay_human::loaders::{clip_npz, interx};
use interplay_human::npz::{NpzIn, NpzOut, npy_data_bytes};
use proptest::prelude::*;

/// An npz of one stored member `key.npy` with the given header text and data bytes.
fn npz_member(path: &Path, key: &str, header: &str, data: &[u8]) {
    let mut npy = b"\x93NUMPY\x01\x00".to_vec();
    npy.extend((header.len() as u16).to_le_bytes());
    npy.extend(header.as_bytes());
    npy.extend(data);
    let mut zip = zip::ZipWriter::new(std::fs::File::create(path).expect("create"));
    let opts =
        zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    zip.start_file(format!("{key}.npy"), opts).expect("member");
    zip.write_all(&npy).expect("write");
    zip.finish().expect("finish");
}

#[test]
fn a_header_claiming_more_than_the_file_holds_is_an_error() {
    let dir = tempfile::tempdir().expect("tmp");
    let path = dir.path().join("a.npz");
    let header = "{'descr': '<f8', 'fortran_order': False, 'shape': (999999999999, 3), }\n";
    npz_member(&path, "x", header, &[0; 24]);
    let err = NpzIn::open(&path).err().expect("refused");
    assert!(
        err.to_string().contains("needs 23999999999976 bytes"),
        "{err}"
    );
    // The same header with its data is read.
    let header = "{'descr': '<f8', 'fortran_order': False, 'shape': (1, 3), }\n";
    npz_member(&path, "x", header, &[0; 24]);
    let mut z = NpzIn::open(&path).expect("opens");
    assert_eq!(z.f64("x").expect("reads").shape(), &[1, 3]);
}

#[test]
fn header_sizes() {
    let h = |text: &str| {
        let mut v = b"\x93NUMPY\x01\x00".to_vec();
        v.extend((text.len() as u16).to_le_bytes());
        v.extend(text.as_bytes());
        npy_data_bytes(&v)
    };
    assert_eq!(h("{'descr': '<f4', 'shape': (2, 5), }"), Ok((45, 40)));
    assert_eq!(h("{'descr': '|b1', 'shape': (), }").map(|x| x.1), Ok(1));
    assert!(h("{'descr': '<f8', 'shape': (99999999999, 99999999999), }").is_err());
    assert!(h("{'descr': '<f8'}").is_err());
    assert!(npy_data_bytes(b"PK").is_err());
}

/// A clip whose arrays are given (no validation on writing, as a broken exporter).
fn write_clip(path: &Path, frames: usize, fps: f64, value: f64, name: &str) {
    let mut out = NpzOut::new();
    let meta = format!(
        "{{\"schema\": \"interplay.clip/1\", \"name\": {name:?}, \"category\": \"hug\", \"source\": \"x\"}}"
    );
    out.utf8("meta", &meta);
    out.f64("fps", &[], vec![fps]).expect("fps");
    for i in 0..2 {
        let n = frames * 3;
        out.f64(&format!("p{i}_root_orient"), &[frames, 3], vec![value; n])
            .expect("root");
        out.f64(
            &format!("p{i}_pose_body"),
            &[frames, 63],
            vec![value; frames * 63],
        )
        .expect("body");
        out.f64(&format!("p{i}_trans"), &[frames, 3], vec![value; n])
            .expect("trans");
        out.f64(&format!("p{i}_betas"), &[10], vec![value; 10])
            .expect("betas");
    }
    out.write(path).expect("write");
}

#[test]
fn implausible_clips_are_errors() {
    let dir = tempfile::tempdir().expect("tmp");
    let path = dir.path().join("c.npz");
    for (frames, fps, value, want) in [
        // The value is in every array: the shape parameters are checked first.
        (2, 30.0, 1e200, "shape parameter 1e200 is not within ±100"),
        (2, 1e-300, 0.0, "fps"),
        (2, 1e300, 0.0, "fps"),
        (0, 30.0, 0.0, "no frames"),
    ] {
        write_clip(&path, frames, fps, value, "c");
        let err = clip_npz::load_clip(&path).expect_err(want);
        assert!(err.to_string().contains(want), "{want}: {err}");
    }
    write_clip(&path, 2, 30.0, 0.1, "c");
    clip_npz::load_clip(&path).expect("a sane clip loads");
}

fn interx_person(path: &Path, frames: usize, value: f64) {
    let mut out = NpzOut::new();
    out.f64("root_orient", &[frames, 3], vec![value; frames * 3])
        .expect("root");
    out.f64("pose_body", &[frames, 63], vec![value; frames * 63])
        .expect("body");
    out.f64("trans", &[frames, 3], vec![value; frames * 3])
        .expect("trans");
    out.f64("betas", &[10], vec![0.0; 10]).expect("betas");
    out.write(path).expect("write");
}

#[test]
fn an_interx_sequence_of_no_frames_is_an_error() {
    let dir = tempfile::tempdir().expect("tmp");
    let seq = dir.path().join("G001T000A001R000");
    std::fs::create_dir_all(&seq).expect("mkdir");
    interx_person(&seq.join("P1.npz"), 0, 0.0);
    interx_person(&seq.join("P2.npz"), 0, 0.0);
    let err = interx::load_sequence(&seq, BuiltinBody::shared(), None).expect_err("empty");
    assert!(err.to_string().contains("no frames"), "{err}");
}

/// Values a broken file may hold.
fn odd_value() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        Just(0.5),
        Just(-3.0),
        Just(1e200),
        Just(-1e300),
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(1e-300),
        any::<f64>(),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, failure_persistence: None, ..ProptestConfig::default() })]

    /// Arbitrary bytes as an npz: an error, not a panic.
    #[test]
    fn random_bytes_are_not_a_panic(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        let dir = tempfile::tempdir().expect("tmp");
        let path = dir.path().join("x.npz");
        std::fs::write(&path, &bytes).expect("write");
        let _ = clip_npz::load_clip(&path);
    }

    /// Arbitrary header text over a few data bytes.
    #[test]
    fn random_headers_are_not_a_panic(
        descr in "[<>|]?[fiub][0-9]{0,3}",
        dims in proptest::collection::vec(any::<u64>(), 0..4),
        junk in "[ -~]{0,20}",
        data in 0usize..64,
    ) {
        let shape: Vec<String> = dims.iter().map(|d| (d % 1_000_000_000_000).to_string()).collect();
        let header = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': ({}), }}{junk}\n", shape.join(", "));
        let dir = tempfile::tempdir().expect("tmp");
        let path = dir.path().join("x.npz");
        npz_member(&path, "p0_root_orient", &header, &vec![0; data]);
        if let Ok(mut z) = NpzIn::open(&path) {
            let _ = z.f64("p0_root_orient");
        }
        let _ = clip_npz::load_clip(&path);
        let _ = npy_data_bytes(header.as_bytes());
    }

    /// Clips of any frame count, fps and values: a clip that passes validation, or an error.
    #[test]
    fn odd_clips_are_not_a_panic(frames in 0usize..4, fps in odd_value(), value in odd_value()) {
        let dir = tempfile::tempdir().expect("tmp");
        let path = dir.path().join("c.npz");
        write_clip(&path, frames, fps, value, "../c");
        if let Ok(clip) = clip_npz::load_clip(&path) {
            clip.validate().expect("a loaded clip is valid");
        }
    }

    /// Inter-X sequences of any frame count and values, resampled or not.
    #[test]
    fn odd_interx_sequences_are_not_a_panic(
        f1 in 0usize..4,
        f2 in 0usize..4,
        value in odd_value(),
        fps in prop_oneof![Just(None), Just(Some(30.0)), Just(Some(1e-300))],
    ) {
        let dir = tempfile::tempdir().expect("tmp");
        let seq = dir.path().join("G001T000A001R000");
        std::fs::create_dir_all(&seq).expect("mkdir");
        interx_person(&seq.join("P1.npz"), f1, value);
        interx_person(&seq.join("P2.npz"), f2, value);
        let _ = interx::load_sequence(&seq, BuiltinBody::shared(), fps);
    }
}
