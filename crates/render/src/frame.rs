//! An RGB8 image, row-major `height × width × 3` (the layout PettingZoo's `render()` returns).

use crate::error::{RenderError, Result};
use crate::scene::Rgb;

/// Largest accepted side length (pixels); GIF cannot store more than 65535 either.
pub const MAX_SIDE: u32 = 16_384;

/// An RGB8 frame.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Frame {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Row-major pixels, 3 bytes (R, G, B) each: `rgb[3 * (y * width + x) + c]`.
    pub rgb: Vec<u8>,
}

impl Frame {
    /// A black frame; both sides must be in `1..=MAX_SIDE`.
    pub fn new(width: u32, height: u32) -> Result<Self> {
        check_size(width, height)?;
        Ok(Frame {
            width,
            height,
            rgb: vec![0; width as usize * height as usize * 3],
        })
    }

    /// Checks the sizes and the buffer length.
    pub fn validate(&self) -> Result<()> {
        check_size(self.width, self.height)?;
        let expected = self.width as usize * self.height as usize * 3;
        if self.rgb.len() != expected {
            return Err(RenderError::InvalidFrame(format!(
                "{}×{} frame needs {expected} bytes, buffer has {}",
                self.width,
                self.height,
                self.rgb.len()
            )));
        }
        Ok(())
    }

    /// The colour at `(x, y)`, `None` outside the frame.
    pub fn pixel(&self, x: u32, y: u32) -> Option<Rgb> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let i = 3 * (y as usize * self.width as usize + x as usize);
        self.rgb.get(i..i + 3).map(|p| [p[0], p[1], p[2]])
    }

    /// Resizes the frame (contents unspecified afterwards).
    pub fn resize(&mut self, width: u32, height: u32) -> Result<()> {
        check_size(width, height)?;
        self.width = width;
        self.height = height;
        self.rgb.resize(width as usize * height as usize * 3, 0);
        Ok(())
    }
}

fn check_size(width: u32, height: u32) -> Result<()> {
    if width == 0 || height == 0 || width > MAX_SIDE || height > MAX_SIDE {
        return Err(RenderError::InvalidFrame(format!(
            "size {width}×{height} must be 1..={MAX_SIDE} on each side"
        )));
    }
    Ok(())
}
