//! The CLI's `render_cmd` (compiled here from the cli crate's source so the function is tested
//! before the binary wires it): writes a PNG and a GIF of the H1 pair that decode back.

#[path = "../../cli/src/render_cmd.rs"]
mod render_cmd;

use std::fs::File;
use std::io::BufReader;

#[test]
fn renders_the_h1_pair_to_png_and_gif() {
    let dir = tempfile::tempdir().expect("tempdir");
    let png_path = dir.path().join("pair.png");
    let msg = render_cmd::render_robot_pose("h1", &png_path, 160, 120).expect("png");
    assert!(msg.contains("PNG") && msg.contains("64 shapes"), "{msg}");
    let decoder = png::Decoder::new(BufReader::new(File::open(&png_path).expect("open")));
    let info = decoder.read_info().expect("png header").info().clone();
    assert_eq!((info.width, info.height), (160, 120));

    let gif_path = dir.path().join("pair.gif");
    let msg = render_cmd::render_robot_pose("h1", &gif_path, 64, 48).expect("gif");
    assert!(msg.contains("48 frames"), "{msg}");
    let mut decoder = gif::DecodeOptions::new()
        .read_info(File::open(&gif_path).expect("open"))
        .expect("gif header");
    let mut frames = 0;
    while decoder.read_next_frame().expect("gif frame").is_some() {
        frames += 1;
    }
    assert_eq!(frames, 48);
}

#[test]
fn rejects_unknown_targets_and_extensions() {
    let dir = tempfile::tempdir().expect("tempdir");
    let err = render_cmd::render_robot_pose("nosuchbot", &dir.path().join("a.png"), 32, 32)
        .expect_err("unknown robot");
    assert!(
        err.to_string().contains("unknown robot 'nosuchbot'"),
        "{err}"
    );
    let err = render_cmd::render_robot_pose("h1", &dir.path().join("a.bmp"), 32, 32)
        .expect_err("unknown extension");
    assert!(err.to_string().contains("use .png or .gif"), "{err}");
    assert!(!dir.path().join("a.bmp").exists());
}
