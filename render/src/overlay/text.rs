//! Text labels with the shipped DejaVu Sans (render/fonts/, Bitstream Vera license), rasterised
//! by ab_glyph into coverage, then composited like every other overlay.

use ab_glyph::{Font as _, FontRef, PxScale, ScaleFont as _};
use glam::Vec2;

use super::{Coverage, Rect};
use crate::image::RgbaImage;
use crate::{Error, Result};

/// DejaVu Sans, compiled into the crate so that output never depends on system fonts.
static DEJAVU_SANS: &[u8] = include_bytes!("../../fonts/DejaVuSans.ttf");

/// A parsed font for labels.
#[derive(Debug, Clone)]
pub struct Font {
    font: FontRef<'static>,
}

impl Font {
    /// The shipped DejaVu Sans as TrueType bytes (for other rasterisers, e.g. a plotting crate's
    /// font registry), so every picture georay writes uses the one compiled-in face.
    pub fn dejavu_sans_ttf() -> &'static [u8] {
        DEJAVU_SANS
    }

    /// The shipped DejaVu Sans.
    pub fn dejavu_sans() -> Result<Self> {
        FontRef::try_from_slice(DEJAVU_SANS)
            .map(|font| Self { font })
            .map_err(|e| Error::Font(format!("DejaVuSans.ttf: {e}")))
    }

    /// Width and height in pixels of the layout box of `text` at `size_px` (line height times
    /// the number of lines; width of the longest line's advances).
    pub fn measure(&self, text: &str, size_px: f32) -> (f32, f32) {
        let scaled = self.font.as_scaled(PxScale::from(size_px));
        let line_h = scaled.ascent() - scaled.descent() + scaled.line_gap();
        let mut width: f32 = 0.0;
        let mut lines = 0;
        for line in text.split('\n') {
            lines += 1;
            width = width.max(self.line_advances(line, size_px).last().copied().unwrap_or(0.0));
        }
        (width, line_h * lines as f32 - scaled.line_gap())
    }

    /// Pen positions after each glyph of `line` (with kerning).
    fn line_advances(&self, line: &str, size_px: f32) -> Vec<f32> {
        let scaled = self.font.as_scaled(PxScale::from(size_px));
        let mut x = 0.0;
        let mut previous = None;
        let mut out = Vec::with_capacity(line.len());
        for ch in line.chars() {
            let id = scaled.glyph_id(ch);
            if let Some(p) = previous {
                x += scaled.kern(p, id);
            }
            x += scaled.h_advance(id);
            out.push(x);
            previous = Some(id);
        }
        out
    }
}

/// Draws `text` (lines split at `\n`) with its layout box's top-left corner at `top_left`, glyphs
/// `size_px` high (ascent to descent). Returns the layout box in whole pixels.
pub fn draw_text(image: &mut RgbaImage, font: &Font, text: &str, top_left: Vec2, size_px: f32, color: [u8; 4]) -> Rect {
    let scale = PxScale::from(size_px);
    let scaled = font.font.as_scaled(scale);
    let (width, height) = font.measure(text, size_px);
    let line_h = scaled.ascent() - scaled.descent() + scaled.line_gap();
    let x0 = top_left.x.floor() as i32;
    let y0 = top_left.y.floor() as i32;
    let mut cov = Coverage::new(image, x0 - 2, y0 - 2, x0 + width.ceil() as i32 + 4, y0 + height.ceil() as i32 + 4);
    for (row, line) in text.split('\n').enumerate() {
        let baseline = top_left.y + scaled.ascent() + line_h * row as f32;
        let mut pen = top_left.x;
        let mut previous = None;
        for ch in line.chars() {
            let id = scaled.glyph_id(ch);
            if let Some(p) = previous {
                pen += scaled.kern(p, id);
            }
            let glyph = id.with_scale_and_position(scale, ab_glyph::point(pen, baseline));
            if let Some(outlined) = font.font.outline_glyph(glyph) {
                let bounds = outlined.px_bounds();
                let (bx, by) = (bounds.min.x as i32, bounds.min.y as i32);
                outlined.draw(|gx, gy, c| cov.max(bx + gx as i32, by + gy as i32, c));
            }
            pen += scaled.h_advance(id);
            previous = Some(id);
        }
    }
    cov.blend_into(image, color);
    Rect::new(x0, y0, width.ceil() as u32, height.ceil() as u32)
}
