//! 2D overlays drawn on the CPU into an [`RgbaImage`]: markers, anti-aliased lines, polygons,
//! rectangles, text and colour-bar legends; deterministic (plain f32 arithmetic, fixed order).
//!
//! Coordinates are pixels, continuous: the centre of pixel (i, j) is (i + 0.5, j + 0.5).
//! Colours are straight-alpha RGBA, composited source-over.

mod legend;
mod shapes;
mod text;

pub use legend::{draw_legend, Legend};
pub use shapes::{draw_line, draw_marker, draw_polyline, fill_polygon, fill_rect, stroke_polygon, stroke_rect, Marker};
pub use text::{draw_text, Font};

use crate::image::RgbaImage;

/// An axis-aligned rectangle of whole pixels: columns `x..x + width`, rows `y..y + height`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Rect {
    /// Left column.
    pub x: i32,
    /// Top row.
    pub y: i32,
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
}

impl Rect {
    /// A rectangle from its top-left corner and size.
    pub fn new(x: i32, y: i32, width: u32, height: u32) -> Self {
        Self { x, y, width, height }
    }

    /// Whether pixel (px, py) is inside.
    pub fn contains(&self, px: i32, py: i32) -> bool {
        px >= self.x
            && py >= self.y
            && i64::from(px) < i64::from(self.x) + i64::from(self.width)
            && i64::from(py) < i64::from(self.y) + i64::from(self.height)
    }
}

/// Composites `color` with extra `coverage` in [0, 1] over pixel (x, y); ignored outside.
pub(crate) fn blend(image: &mut RgbaImage, x: i32, y: i32, color: [u8; 4], coverage: f32) {
    if x < 0 || y < 0 || coverage <= 0.0 {
        return;
    }
    let (x, y) = (x as u32, y as u32);
    let Some(dst) = image.pixel(x, y) else { return };
    let a_src = f32::from(color[3]) / 255.0 * coverage.min(1.0);
    let a_dst = f32::from(dst[3]) / 255.0;
    let a_out = a_src + a_dst * (1.0 - a_src);
    if a_out <= 0.0 {
        return;
    }
    let mut out = [0u8; 4];
    for c in 0..3 {
        let v = (f32::from(color[c]) * a_src + f32::from(dst[c]) * a_dst * (1.0 - a_src)) / a_out;
        out[c] = v.round().clamp(0.0, 255.0) as u8;
    }
    out[3] = (a_out * 255.0).round().clamp(0.0, 255.0) as u8;
    image.set_pixel(x, y, out);
}

/// Coverage of a pixel window, accumulated (max or sum) before one blend per pixel, so that
/// overlapping parts of one shape (polyline joints) do not darken twice.
pub(crate) struct Coverage {
    x0: i32,
    y0: i32,
    width: usize,
    height: usize,
    values: Vec<f32>,
}

impl Coverage {
    /// Covers the window `[x0, x1) x [y0, y1)` clipped to `image`.
    pub(crate) fn new(image: &RgbaImage, x0: i32, y0: i32, x1: i32, y1: i32) -> Self {
        let x0 = x0.max(0);
        let y0 = y0.max(0);
        let x1 = x1.min(image.width as i32).max(x0);
        let y1 = y1.min(image.height as i32).max(y0);
        let (width, height) = ((x1 - x0) as usize, (y1 - y0) as usize);
        Self { x0, y0, width, height, values: vec![0.0; width * height] }
    }

    /// The clipped window as `(x0, y0, x1, y1)`.
    pub(crate) fn window(&self) -> (i32, i32, i32, i32) {
        (self.x0, self.y0, self.x0 + self.width as i32, self.y0 + self.height as i32)
    }

    fn slot(&mut self, x: i32, y: i32) -> Option<&mut f32> {
        if x < self.x0 || y < self.y0 {
            return None;
        }
        let (i, j) = ((x - self.x0) as usize, (y - self.y0) as usize);
        if i >= self.width || j >= self.height {
            return None;
        }
        self.values.get_mut(j * self.width + i)
    }

    /// Keeps the larger of the stored and the new coverage.
    pub(crate) fn max(&mut self, x: i32, y: i32, c: f32) {
        if let Some(v) = self.slot(x, y) {
            *v = v.max(c);
        }
    }

    /// Adds to the stored coverage.
    pub(crate) fn add(&mut self, x: i32, y: i32, c: f32) {
        if let Some(v) = self.slot(x, y) {
            *v += c;
        }
    }

    /// Blends `color` with the accumulated coverage (clamped to 1).
    pub(crate) fn blend_into(&self, image: &mut RgbaImage, color: [u8; 4]) {
        for j in 0..self.height {
            for i in 0..self.width {
                let c = self.values[j * self.width + i];
                blend(image, self.x0 + i as i32, self.y0 + j as i32, color, c.min(1.0));
            }
        }
    }
}
