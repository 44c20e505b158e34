//! PNG and GIF files decode back (with the png/gif crates' decoders) to the right size,
//! pixels and frame count; writes are atomic and errors name the file.

use std::fs::File;
use std::io::BufReader;
use std::path::Path;

use interplay_render::{Frame, GifWriter, RenderError, palette, write_gif, write_png};

/// A deterministic test card: colour bands and a gradient.
fn card(width: u32, height: u32, shift: u32) -> Frame {
    let mut frame = Frame::new(width, height).expect("frame");
    for y in 0..height {
        for x in 0..width {
            let i = 3 * (y * width + x) as usize;
            let band = ((x + shift) * 4 / width) as usize;
            let colors: [[u8; 3]; 4] =
                [[220, 40, 40], [40, 200, 60], [50, 80, 230], [240, 240, 240]];
            let mut c = colors[band % 4];
            c[1] = c[1].saturating_sub((y * 60 / height) as u8);
            frame.rgb[i..i + 3].copy_from_slice(&c);
        }
    }
    frame
}

fn leftovers(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .expect("read dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp"))
        .collect()
}

#[test]
fn png_round_trips_exactly() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("card.png");
    let frame = card(37, 23, 0);
    write_png(&path, &frame).expect("write");
    let decoder = png::Decoder::new(BufReader::new(File::open(&path).expect("open")));
    let mut reader = decoder.read_info().expect("header");
    let mut buf = vec![0; reader.output_buffer_size().expect("size")];
    let info = reader.next_frame(&mut buf).expect("frame");
    assert_eq!((info.width, info.height), (37, 23));
    assert_eq!(info.color_type, png::ColorType::Rgb);
    assert_eq!(&buf[..info.buffer_size()], &frame.rgb[..]);
    assert!(leftovers(dir.path()).is_empty());
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(&path)
            .expect("metadata")
            .permissions()
            .mode();
        assert_eq!(
            mode & 0o777,
            0o644,
            "not left private like a temporary file"
        );
    }
    // Overwriting replaces the file in place.
    write_png(&path, &card(5, 4, 1)).expect("rewrite");
    let decoder = png::Decoder::new(BufReader::new(File::open(&path).expect("open")));
    assert_eq!(decoder.read_info().expect("header").info().width, 5);
}

#[test]
fn gif_has_every_frame_at_the_right_size_and_delay() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("anim.gif");
    let frames: Vec<Frame> = (0..5).map(|i| card(40, 30, i * 3)).collect();
    write_gif(&path, &frames, 25.0).expect("write");
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options
        .read_info(File::open(&path).expect("open"))
        .expect("header");
    assert_eq!((decoder.width(), decoder.height()), (40, 30));
    let mut count = 0;
    while let Some(f) = decoder.read_next_frame().expect("frame") {
        assert_eq!((f.width, f.height), (40, 30));
        assert_eq!(f.delay, 4, "25 fps is 4 centiseconds per frame");
        // Palette quantization is lossy but close on a few-colour image.
        let src = &frames[count].rgb;
        let err: u64 = f
            .buffer
            .chunks(4)
            .zip(src.chunks(3))
            .map(|(d, s)| (0..3).map(|c| u64::from(d[c].abs_diff(s[c]))).sum::<u64>())
            .sum();
        let mean = err as f64 / (40.0 * 30.0 * 3.0);
        assert!(mean < 4.0, "frame {count}: mean abs error {mean}");
        count += 1;
    }
    assert_eq!(count, 5);
    assert!(leftovers(dir.path()).is_empty());
}

#[test]
fn an_unfinished_gif_leaves_nothing_behind() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("partial.gif");
    let mut gif = GifWriter::create(&path, 16, 16, 10.0).expect("create");
    gif.push(&card(16, 16, 0)).expect("push");
    assert_eq!(gif.len(), 1);
    drop(gif);
    assert!(!path.exists());
    assert!(leftovers(dir.path()).is_empty());
}

#[test]
fn writer_errors_name_the_file() {
    let dir = tempfile::tempdir().expect("tempdir");
    let missing = dir.path().join("no/such/dir/x.png");
    let err = write_png(&missing, &card(4, 4, 0)).expect_err("missing dir");
    assert!(matches!(err, RenderError::Io { .. }), "{err}");
    assert!(err.to_string().contains("x.png"), "{err}");

    let path = dir.path().join("a.gif");
    for fps in [0.0, -1.0, f64::NAN, 500.0] {
        let err = GifWriter::create(&path, 8, 8, fps).expect_err("bad fps");
        assert!(err.to_string().contains("a.gif"), "{err}");
    }
    assert!(GifWriter::create(&path, 70_000, 8, 10.0).is_err());
    let mut gif = GifWriter::create(&path, 8, 8, 10.0).expect("create");
    let err = gif.push(&card(9, 8, 0)).expect_err("size mismatch");
    assert!(err.to_string().contains("9×8"), "{err}");
    assert!(gif.finish().is_err(), "a GIF without frames is an error");
    assert!(write_gif(&path, &[], 10.0).is_err());
    assert!(!path.exists());
    let bad = Frame {
        width: 3,
        height: 3,
        rgb: vec![0; 3],
    };
    assert!(matches!(
        write_png(&path, &bad),
        Err(RenderError::InvalidFrame(_))
    ));
}

#[test]
fn the_scene_palette_keeps_shaded_robot_colours_close() {
    use interplay_render::io::{scene_palette_indices, scene_palette_rgb};
    let pal = scene_palette_rgb();
    assert_eq!(pal.len(), 256 * 3);
    // Shaded robot, contact and grey pixels land within a few levels of themselves; the
    // lookup uses 5 bits per channel, so the error bound is the 8-level cell plus the ramp step.
    for base in [
        palette::ROBOT_0,
        palette::ROBOT_1,
        palette::CONTACT,
        [128, 128, 128],
    ] {
        for f in [0.3, 0.55, 0.8, 1.0] {
            let px: Vec<u8> = base.iter().map(|c| (f64::from(*c) * f) as u8).collect();
            let i = usize::from(scene_palette_indices(&px)[0]);
            let got = &pal[3 * i..3 * i + 3];
            let err = px
                .iter()
                .zip(got)
                .map(|(a, b)| (i32::from(*a) - i32::from(*b)).abs())
                .max();
            assert!(err <= Some(12), "{px:?} -> {got:?}");
        }
    }
}
