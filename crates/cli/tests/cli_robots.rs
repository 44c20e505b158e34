//! Robots by name from the command line: `robot list`, `robot info g1`, and retargeting a
//! clip onto a G1 pair.

#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may panic

mod common;

use common::interplay;

#[test]
fn robot_list_names_every_builtin_and_info_reads_the_g1() {
    let (code, stdout, stderr) = interplay(&["robot", "list"]);
    assert_eq!(code, 0, "{stderr}");
    let names: Vec<&str> = stdout
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .collect();
    assert_eq!(names, interplay_robot::builtin_names());

    let (code, stdout, stderr) = interplay(&["robot", "info", "g1", "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["joints"].as_array().map(Vec::len), Some(29), "{v}");
    // 33.341142 kg: the Menagerie G1's mass as MuJoCo compiles it.
    assert!(
        (v["total_mass"].as_f64().unwrap() - 33.341142).abs() < 1e-5,
        "{v}"
    );
}

#[test]
fn a_clip_retargets_onto_a_g1_pair() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let (code, stdout, stderr) = interplay(&[
        "retarget",
        "--robot",
        "g1",
        "--method",
        "direct_copy",
        "--clips",
        "handshake_00",
        "--max-frames",
        "3",
        "--params",
        r#"{"shape_fit": {"iterations": 5}}"#,
        "--out",
        &out.display().to_string(),
    ]);
    assert_eq!(code, 0, "{stdout}\n{stderr}");
    // The reference names the G1's 29 joints, in its URDF's order.
    let npz = std::fs::File::open(out.join("handshake_00/direct_copy.npz")).unwrap();
    let mut zip = zip::ZipArchive::new(npz).unwrap();
    let mut bytes = Vec::new();
    std::io::Read::read_to_end(&mut zip.by_name("joint_names.npy").unwrap(), &mut bytes).unwrap();
    // An npy of bytes: the header, then the names as a JSON list.
    let text = String::from_utf8_lossy(&bytes);
    let json = &text[text.find("\n[").expect("a JSON list")..];
    let names: Vec<String> = serde_json::from_str(json.trim()).unwrap();
    let g1 = interplay_robot::Robot::builtin("g1").unwrap();
    assert_eq!(names, g1.model.dof_names());
    let report: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("handshake_00/direct_copy.report.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(report["report"]["frames"], 3, "{report}");
}
