//! CPU images returned by the renderer and drawn on by overlays: RGBA8 colour and f32 depth.

use crate::{Error, Result};

/// An 8-bit RGBA image, rows top to bottom, no padding (`rgba.len() == width * height * 4`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RgbaImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Pixels, `[r, g, b, a]` each, straight (not premultiplied) alpha.
    pub rgba: Vec<u8>,
}

impl RgbaImage {
    /// A `width` x `height` image filled with `color`.
    pub fn new(width: u32, height: u32, color: [u8; 4]) -> Self {
        let n = width as usize * height as usize;
        Self { width, height, rgba: color.repeat(n) }
    }

    /// Wraps existing pixels; fails when the length does not match the size.
    pub fn from_rgba(width: u32, height: u32, rgba: Vec<u8>) -> Result<Self> {
        let want = width as usize * height as usize * 4;
        if rgba.len() != want {
            return Err(Error::InvalidInput(format!(
                "{width} x {height} RGBA image needs {want} bytes, has {}",
                rgba.len()
            )));
        }
        Ok(Self { width, height, rgba })
    }

    /// The pixel at (x, y), or None outside the image.
    pub fn pixel(&self, x: u32, y: u32) -> Option<[u8; 4]> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let i = (y as usize * self.width as usize + x as usize) * 4;
        let p = self.rgba.get(i..i + 4)?;
        Some([p[0], p[1], p[2], p[3]])
    }

    /// Sets the pixel at (x, y); ignored outside the image.
    pub fn set_pixel(&mut self, x: u32, y: u32, color: [u8; 4]) {
        if x >= self.width || y >= self.height {
            return;
        }
        let i = (y as usize * self.width as usize + x as usize) * 4;
        if let Some(p) = self.rgba.get_mut(i..i + 4) {
            p.copy_from_slice(&color);
        }
    }

    /// Mean absolute difference per channel byte against another image of the same size
    /// (the golden-image metric); None when the sizes differ.
    pub fn mean_abs_diff(&self, other: &RgbaImage) -> Option<f64> {
        if self.width != other.width || self.height != other.height || self.rgba.is_empty() {
            return None;
        }
        let sum: u64 = self.rgba.iter().zip(&other.rgba).map(|(a, b)| u64::from(a.abs_diff(*b))).sum();
        Some(sum as f64 / self.rgba.len() as f64)
    }
}

/// A depth image in metres along the view direction (view-space `-z`), rows top to bottom;
/// pixels no point covered hold `f32::INFINITY`.
#[derive(Debug, Clone, PartialEq)]
pub struct DepthImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Depth per pixel, metres.
    pub depth_m: Vec<f32>,
}

impl DepthImage {
    /// The depth at (x, y), or None outside the image.
    pub fn at(&self, x: u32, y: u32) -> Option<f32> {
        if x >= self.width || y >= self.height {
            return None;
        }
        self.depth_m.get(y as usize * self.width as usize + x as usize).copied()
    }
}
