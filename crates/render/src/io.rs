//! PNG and animated GIF writers. Files are written to a temporary file in the destination's
//! folder and renamed into place, so a killed run never leaves a partial image.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use interplay_core::io::AtomicFile;

use crate::error::{RenderError, Result};
use crate::frame::Frame;

/// NeuQuant sampling speed for GIF palettes (1 best .. 30 fastest); 10 is the gif crate's
/// recommended compromise.
pub const GIF_QUANT_SPEED: i32 = 10;

/// How GIF frames get their 256 colours.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GifPalette {
    /// One global palette built for our shaded scenes (what the renderer's videos use): 48-level ramps of the two
    /// robot colours and the contact colour, 32 greys for ground, sky and ghosts, and a
    /// 5×6×5 colour cube for everything else. Pixels map through a 32×32×32 lookup table
    /// (built once per process), so a frame costs a table lookup per pixel.
    Scene,
    /// A NeuQuant palette per frame (the default: slower, but adapts to arbitrary content).
    #[default]
    Adaptive,
}

/// The scene palette (768 bytes) and its 15-bit lookup table.
struct ScenePalette {
    rgb: Vec<u8>,
    lut: Vec<u8>,
}

fn scene_palette() -> &'static ScenePalette {
    static PALETTE: std::sync::OnceLock<ScenePalette> = std::sync::OnceLock::new();
    PALETTE.get_or_init(build_scene_palette)
}

fn build_scene_palette() -> ScenePalette {
    let mut colors: Vec<[u8; 3]> = Vec::with_capacity(256);
    for base in [
        crate::scene::palette::ROBOT_0,
        crate::scene::palette::ROBOT_1,
        crate::scene::palette::CONTACT,
    ] {
        // Lambert + ambient shading scales the base colour; ramps run from dark to 1.15×.
        for k in 0..48 {
            let f = 0.12 + 1.03 * f64::from(k) / 47.0;
            colors.push(base.map(|c| (f64::from(c) * f).round().clamp(0.0, 255.0) as u8));
        }
    }
    for k in 0..32 {
        let v = (f64::from(k) * 255.0 / 31.0).round() as u8;
        colors.push([v, v, v]);
    }
    for r in 0..5 {
        for g in 0..6 {
            for b in 0..5 {
                let c = |i: u32, n: u32| (f64::from(i) * 255.0 / f64::from(n - 1)).round() as u8;
                colors.push([c(r, 5), c(g, 6), c(b, 5)]);
            }
        }
    }
    colors.truncate(256);
    let lut = (0..32_768u32)
        .map(|i| {
            let cell = [(i >> 10) & 31, (i >> 5) & 31, i & 31].map(|v| (v << 3 | 4) as i32);
            nearest(&colors, cell)
        })
        .collect();
    ScenePalette {
        rgb: colors.iter().flatten().copied().collect(),
        lut,
    }
}

/// Index of the palette colour nearest to `c` (luma-weighted squared distance).
fn nearest(colors: &[[u8; 3]], c: [i32; 3]) -> u8 {
    let d = |p: &[u8; 3]| {
        let e = [0, 1, 2].map(|k| i32::from(p[k]) - c[k]);
        3 * e[0] * e[0] + 6 * e[1] * e[1] + e[2] * e[2]
    };
    colors
        .iter()
        .enumerate()
        .min_by_key(|(_, p)| d(p))
        .map_or(0, |(i, _)| i as u8)
}

/// Maps RGB bytes to scene-palette indices.
pub fn scene_palette_indices(rgb: &[u8]) -> Vec<u8> {
    let lut = &scene_palette().lut;
    rgb.chunks_exact(3)
        .map(|p| {
            let i = (usize::from(p[0] >> 3) << 10)
                | (usize::from(p[1] >> 3) << 5)
                | usize::from(p[2] >> 3);
            lut[i]
        })
        .collect()
}

/// The scene palette's colours as RGB bytes (256 × 3).
pub fn scene_palette_rgb() -> &'static [u8] {
    &scene_palette().rgb
}

/// Writes `frame` as an 8-bit RGB PNG at `path`, atomically.
pub fn write_png(path: impl AsRef<Path>, frame: &Frame) -> Result<()> {
    let path = path.as_ref();
    frame.validate()?;
    let file = create(path)?;
    let mut out = BufWriter::new(file.writer().map_err(|e| io_error(path, e))?);
    encode_png(&mut out, frame).map_err(|e| encode_error(path, e))?;
    out.flush().map_err(|e| io_error(path, e))?;
    drop(out);
    file.commit().map_err(|e| io_error(path, e))
}

fn encode_png(out: impl Write, frame: &Frame) -> std::result::Result<(), png::EncodingError> {
    let mut encoder = png::Encoder::new(out, frame.width, frame.height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header()?;
    writer.write_image_data(&frame.rgb)?;
    writer.finish()
}

/// Writes `frames` as a looping animated GIF at `fps` frames per second, atomically.
pub fn write_gif(path: impl AsRef<Path>, frames: &[Frame], fps: f64) -> Result<()> {
    let path = path.as_ref();
    let first = frames.first().ok_or_else(|| RenderError::InvalidGif {
        path: path.to_path_buf(),
        message: "no frames".into(),
    })?;
    let mut gif = GifWriter::create(path, first.width, first.height, fps)?;
    for frame in frames {
        gif.push(frame)?;
    }
    gif.finish()
}

/// A streaming animated-GIF writer: push frames one at a time (mapped to the global scene
/// palette, or each with its own NeuQuant palette, see [`GifPalette`]), then [`GifWriter::finish`] renames the file into place. Dropping it without
/// finishing removes the temporary file and leaves `path` untouched.
pub struct GifWriter {
    path: PathBuf,
    width: u32,
    height: u32,
    delay_cs: u16,
    frames: usize,
    palette: GifPalette,
    encoder: gif::Encoder<BufWriter<File>>,
    file: AtomicFile,
}

impl std::fmt::Debug for GifWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GifWriter")
            .field("path", &self.path)
            .field("size", &(self.width, self.height))
            .field("delay_cs", &self.delay_cs)
            .field("frames", &self.frames)
            .finish()
    }
}

impl GifWriter {
    /// Starts a GIF of `width × height` frames at `fps` (GIF stores delays in 1/100 s, so the
    /// delay is `round(100 / fps)` centiseconds; fps must be in (0, 100]).
    pub fn create(path: impl AsRef<Path>, width: u32, height: u32, fps: f64) -> Result<Self> {
        Self::create_with(path, width, height, fps, GifPalette::default())
    }

    /// [`GifWriter::create`] with a choice of palette.
    pub fn create_with(
        path: impl AsRef<Path>,
        width: u32,
        height: u32,
        fps: f64,
        palette: GifPalette,
    ) -> Result<Self> {
        let path = path.as_ref().to_path_buf();
        let invalid = |message: String| RenderError::InvalidGif {
            path: path.clone(),
            message,
        };
        if !(fps > 0.0 && fps <= 100.0) {
            return Err(invalid(format!("fps must be in (0, 100], got {fps}")));
        }
        let (Ok(w), Ok(h)) = (u16::try_from(width), u16::try_from(height)) else {
            return Err(invalid(format!("size {width}×{height} exceeds 65535")));
        };
        Frame::new(width, height)?;
        let tmp = create(&path)?;
        let file = tmp.writer().map_err(|e| io_error(&path, e))?;
        let global: &[u8] = match palette {
            GifPalette::Scene => scene_palette_rgb(),
            GifPalette::Adaptive => &[],
        };
        let mut encoder = gif::Encoder::new(BufWriter::new(file), w, h, global)
            .map_err(|e| encode_error(&path, e))?;
        encoder
            .set_repeat(gif::Repeat::Infinite)
            .map_err(|e| encode_error(&path, e))?;
        Ok(GifWriter {
            delay_cs: (100.0 / fps).round().clamp(1.0, f64::from(u16::MAX)) as u16,
            path,
            width,
            height,
            frames: 0,
            palette,
            encoder,
            file: tmp,
        })
    }

    /// Appends one frame; it must have the size given to [`GifWriter::create`].
    pub fn push(&mut self, frame: &Frame) -> Result<()> {
        frame.validate()?;
        if (frame.width, frame.height) != (self.width, self.height) {
            return Err(RenderError::InvalidGif {
                path: self.path.clone(),
                message: format!(
                    "frame {} is {}×{}, the GIF is {}×{}",
                    self.frames, frame.width, frame.height, self.width, self.height
                ),
            });
        }
        // Sizes were checked against u16 in `create`.
        let (w, h) = (self.width as u16, self.height as u16);
        let mut gif_frame = match self.palette {
            GifPalette::Scene => {
                gif::Frame::from_indexed_pixels(w, h, scene_palette_indices(&frame.rgb), None)
            }
            GifPalette::Adaptive => gif::Frame::from_rgb_speed(w, h, &frame.rgb, GIF_QUANT_SPEED),
        };
        gif_frame.delay = self.delay_cs;
        self.encoder
            .write_frame(&gif_frame)
            .map_err(|e| encode_error(&self.path, e))?;
        self.frames += 1;
        Ok(())
    }

    /// Number of frames pushed so far.
    pub fn len(&self) -> usize {
        self.frames
    }

    /// Whether no frame was pushed yet.
    pub fn is_empty(&self) -> bool {
        self.frames == 0
    }

    /// Writes the trailer and renames the file into place; fails on a GIF without frames.
    pub fn finish(self) -> Result<()> {
        let GifWriter {
            path,
            frames,
            encoder,
            file,
            ..
        } = self;
        if frames == 0 {
            return Err(RenderError::InvalidGif {
                path,
                message: "no frames".into(),
            });
        }
        let mut out = encoder.into_inner().map_err(|e| encode_error(&path, e))?;
        out.flush().map_err(|e| io_error(&path, e))?;
        drop(out);
        file.commit().map_err(|e| io_error(&path, e))
    }
}

/// The atomic file an image is written through (a hidden temporary beside `path`).
fn create(path: &Path) -> Result<AtomicFile> {
    AtomicFile::create(path).map_err(|e| io_error(path, e))
}

fn io_error(path: &Path, source: std::io::Error) -> RenderError {
    RenderError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn encode_error(path: &Path, e: impl std::fmt::Display) -> RenderError {
    RenderError::Encode {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}
