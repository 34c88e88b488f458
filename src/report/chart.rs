//! A small deterministic line chart (axes, ticks, grid, legend) drawn with georay-render's overlays.

use georay_render::overlay::{draw_line, draw_polyline, draw_text, fill_rect, stroke_rect, Font, Rect};
use georay_render::RgbaImage;
use glam::Vec2;

/// One line of a chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// RGBA colour.
    pub color: [u8; 4],
    /// Points `(x, y)` in data units, drawn in order.
    pub points: Vec<[f64; 2]>,
}

/// A line chart.
#[derive(Debug, Clone, PartialEq)]
pub struct LineChart {
    /// Title above the plot.
    pub title: String,
    /// Label under the x axis.
    pub x_label: String,
    /// Label of the y axis (drawn above it).
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
    /// Same scale on both axes (top views).
    pub equal_aspect: bool,
    /// Image width, pixels.
    pub width_px: u32,
    /// Image height, pixels.
    pub height_px: u32,
}

/// Distinct colours for series (colour-blind safe: Okabe-Ito).
pub const PALETTE: [[u8; 4]; 6] = [
    [0, 114, 178, 255],
    [213, 94, 0, 255],
    [0, 158, 115, 255],
    [204, 121, 167, 255],
    [230, 159, 0, 255],
    [86, 180, 233, 255],
];
/// Ground-truth colour.
pub const GREY: [u8; 4] = [90, 90, 90, 255];

const MARGIN_LEFT: f32 = 90.0;
const MARGIN_RIGHT: f32 = 20.0;
const MARGIN_TOP: f32 = 50.0;
const MARGIN_BOTTOM: f32 = 55.0;
const TEXT_PX: f32 = 14.0;
const BLACK: [u8; 4] = [20, 20, 20, 255];
const GRID: [u8; 4] = [225, 225, 225, 255];
/// A line keeps at most this many points per pixel of plot width (stride decimation).
const POINTS_PER_PIXEL: usize = 2;

/// A "nice" tick step (1, 2 or 5 times a power of ten) giving about `target` ticks over `span`.
fn tick_step(span: f64, target: f64) -> f64 {
    let raw = (span / target).max(f64::MIN_POSITIVE);
    let power = 10f64.powf(raw.log10().floor());
    let m = raw / power;
    power
        * if m < 1.5 {
            1.0
        } else if m < 3.5 {
            2.0
        } else if m < 7.5 {
            5.0
        } else {
            10.0
        }
}

/// Tick values in [lo, hi] with their labels (as many decimals as the step needs).
fn ticks(lo: f64, hi: f64, target: f64) -> Vec<(f64, String)> {
    let step = tick_step(hi - lo, target);
    let decimals = (-step.log10().floor()).clamp(0.0, 6.0) as usize;
    let first = (lo / step).ceil() as i64;
    (first..)
        .map(|k| k as f64 * step)
        .take_while(|v| *v <= hi)
        .take(100)
        .map(|v| (v, format!("{v:.decimals$}")))
        .collect()
}

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) =
        values.filter(|v| v.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = if hi > lo { 0.04 * (hi - lo) } else { lo.abs().max(1.0) * 0.5 };
    (lo - pad, hi + pad)
}

impl LineChart {
    /// Draw the chart.
    pub fn draw(&self, font: &Font) -> RgbaImage {
        let mut image = RgbaImage::new(self.width_px, self.height_px, [255, 255, 255, 255]);
        let plot = Rect::new(
            MARGIN_LEFT as i32,
            MARGIN_TOP as i32,
            (self.width_px as f32 - MARGIN_LEFT - MARGIN_RIGHT).max(10.0) as u32,
            (self.height_px as f32 - MARGIN_TOP - MARGIN_BOTTOM).max(10.0) as u32,
        );
        let (pw, ph) = (f64::from(plot.width), f64::from(plot.height));
        let all = || self.series.iter().flat_map(|s| s.points.iter());
        let (mut x0, mut x1) = range(all().map(|p| p[0]));
        let (mut y0, mut y1) = range(all().map(|p| p[1]));
        if self.equal_aspect {
            // Widen the tighter axis so one metre is as many pixels on both.
            let per_px = ((x1 - x0) / pw).max((y1 - y0) / ph);
            let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
            (x0, x1) = (cx - 0.5 * per_px * pw, cx + 0.5 * per_px * pw);
            (y0, y1) = (cy - 0.5 * per_px * ph, cy + 0.5 * per_px * ph);
        }
        let to_px = |p: &[f64; 2]| {
            Vec2::new(
                (f64::from(plot.x) + (p[0] - x0) / (x1 - x0) * pw) as f32,
                (f64::from(plot.y) + ph - (p[1] - y0) / (y1 - y0) * ph) as f32,
            )
        };
        let (left, top) = (plot.x as f32, plot.y as f32);
        let (right, bottom) = (left + plot.width as f32, top + plot.height as f32);
        for (x, text) in ticks(x0, x1, 8.0) {
            let px = to_px(&[x, y0]).x;
            draw_line(&mut image, Vec2::new(px, top), Vec2::new(px, bottom), 1.0, GRID);
            let (w, _) = font.measure(&text, TEXT_PX);
            draw_text(&mut image, font, &text, Vec2::new(px - 0.5 * w, bottom + 6.0), TEXT_PX, BLACK);
        }
        for (y, text) in ticks(y0, y1, 6.0) {
            let py = to_px(&[x0, y]).y;
            draw_line(&mut image, Vec2::new(left, py), Vec2::new(right, py), 1.0, GRID);
            let (w, h) = font.measure(&text, TEXT_PX);
            draw_text(&mut image, font, &text, Vec2::new(left - w - 6.0, py - 0.5 * h), TEXT_PX, BLACK);
        }
        stroke_rect(&mut image, plot, 1, BLACK);
        let stride_limit = (plot.width as usize * POINTS_PER_PIXEL).max(2);
        for s in &self.series {
            let stride = s.points.len().div_ceil(stride_limit).max(1);
            let mut pts: Vec<Vec2> = s.points.iter().step_by(stride).map(to_px).collect();
            if let Some(last) = s.points.last().filter(|_| (s.points.len() - 1) % stride != 0) {
                pts.push(to_px(last));
            }
            draw_polyline(&mut image, &pts, 1.5, s.color);
        }
        let (tw, _) = font.measure(&self.title, TEXT_PX + 4.0);
        draw_text(
            &mut image,
            font,
            &self.title,
            Vec2::new(0.5 * (self.width_px as f32 - tw), 10.0),
            TEXT_PX + 4.0,
            BLACK,
        );
        let (xw, _) = font.measure(&self.x_label, TEXT_PX);
        draw_text(&mut image, font, &self.x_label, Vec2::new(0.5 * (left + right - xw), bottom + 28.0), TEXT_PX, BLACK);
        draw_text(&mut image, font, &self.y_label, Vec2::new(8.0, top - 22.0), TEXT_PX, BLACK);
        self.draw_legend(&mut image, font, right, top);
        image
    }

    fn draw_legend(&self, image: &mut RgbaImage, font: &Font, right: f32, top: f32) {
        let width = self.series.iter().map(|s| font.measure(&s.label, TEXT_PX).0).fold(0.0f32, f32::max) + 40.0;
        let row = TEXT_PX + 6.0;
        let bx = right - width - 8.0;
        let height = row * self.series.len() as f32 + 6.0;
        fill_rect(image, Rect::new(bx as i32, (top + 8.0) as i32, width as u32, height as u32), [255, 255, 255, 220]);
        for (k, s) in self.series.iter().enumerate() {
            let y = top + 12.0 + row * k as f32;
            draw_line(
                image,
                Vec2::new(bx + 6.0, y + 0.5 * TEXT_PX),
                Vec2::new(bx + 28.0, y + 0.5 * TEXT_PX),
                2.5,
                s.color,
            );
            draw_text(image, font, &s.label, Vec2::new(bx + 34.0, y), TEXT_PX, BLACK);
        }
    }
}
