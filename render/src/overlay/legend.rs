//! A colour-bar legend: the colour map as a vertical bar, max at the top, min at the bottom, with
//! labels and an optional title.

use glam::Vec2;

use super::shapes::{fill_rect, stroke_rect};
use super::text::{draw_text, Font};
use super::Rect;
use crate::colormap::ColorMap;
use crate::image::RgbaImage;

/// What a legend shows.
#[derive(Debug, Clone, PartialEq)]
pub struct Legend {
    /// The colour map drawn.
    pub map: ColorMap,
    /// Value at the bottom of the bar.
    pub min: f32,
    /// Value at the top of the bar.
    pub max: f32,
    /// Decimals in the min/max labels.
    pub decimals: usize,
    /// Text after each value, e.g. " m".
    pub unit: String,
    /// Line above the bar, e.g. "height".
    pub title: Option<String>,
    /// Label and title height, pixels.
    pub text_size_px: f32,
    /// Label, title and frame colour.
    pub text_color: [u8; 4],
    /// Colour of a box behind the whole legend (alpha 0 for none).
    pub backdrop: [u8; 4],
}

impl Default for Legend {
    fn default() -> Self {
        Self {
            map: ColorMap::Turbo,
            min: 0.0,
            max: 1.0,
            decimals: 2,
            unit: String::new(),
            title: None,
            text_size_px: 12.0,
            text_color: [255, 255, 255, 255],
            backdrop: [0, 0, 0, 160],
        }
    }
}

/// Draws `legend` with its colour bar filling `bar` (labels go to the right of it, the title
/// above). Returns the box of everything drawn.
pub fn draw_legend(image: &mut RgbaImage, font: &Font, legend: &Legend, bar: Rect) -> Rect {
    let label = |v: f32| format!("{v:.*}{}", legend.decimals, legend.unit);
    let (max_label, min_label) = (label(legend.max), label(legend.min));
    let size = legend.text_size_px;
    let (w_max, h_text) = font.measure(&max_label, size);
    let (w_min, _) = font.measure(&min_label, size);
    let title_h = legend.title.as_ref().map_or(0.0, |t| font.measure(t, size).1 + 2.0);
    let title_w = legend.title.as_ref().map_or(0.0, |t| font.measure(t, size).0);
    let pad = 3;
    let label_x = bar.x + bar.width as i32 + pad;
    let right = (label_x + w_max.max(w_min).ceil() as i32).max(bar.x + title_w.ceil() as i32);
    let top = bar.y - title_h.ceil() as i32 - (h_text * 0.5).ceil() as i32;
    let bottom = bar.y + bar.height as i32 + (h_text * 0.5).ceil() as i32;
    let outer = Rect::new(bar.x - pad, top - pad, (right - bar.x + 2 * pad) as u32, (bottom - top + 2 * pad) as u32);
    if legend.backdrop[3] > 0 {
        fill_rect(image, outer, legend.backdrop);
    }
    // Row k of the bar (0 at the top) shows the value at its centre.
    let rows = bar.height.max(1);
    for k in 0..bar.height {
        let t = 1.0 - (k as f32 + 0.5) / rows as f32;
        let color = legend.map.map(t, 0.0, 1.0);
        fill_rect(image, Rect::new(bar.x, bar.y + k as i32, bar.width, 1), color);
    }
    stroke_rect(image, Rect::new(bar.x - 1, bar.y - 1, bar.width + 2, bar.height + 2), 1, legend.text_color);
    let half = h_text * 0.5;
    draw_text(image, font, &max_label, Vec2::new(label_x as f32, bar.y as f32 - half), size, legend.text_color);
    let min_y = (bar.y + bar.height as i32) as f32 - half;
    draw_text(image, font, &min_label, Vec2::new(label_x as f32, min_y), size, legend.text_color);
    if let Some(title) = &legend.title {
        let title_y = bar.y as f32 - half - title_h;
        draw_text(image, font, title, Vec2::new(bar.x as f32, title_y), size, legend.text_color);
    }
    outer
}
