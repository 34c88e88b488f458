//! Markers, anti-aliased lines and polylines, rectangles and polygons (filled and outlined).

use glam::Vec2;

use super::{blend, Coverage, Rect};
use crate::image::RgbaImage;

/// Sub-rows per pixel row when filling polygons (coverage is exact along x).
const POLYGON_SUBROWS: u32 = 4;

/// Marker shapes for image points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// An upright `+`.
    Cross,
    /// A diagonal `x`.
    DiagonalCross,
    /// A circle outline.
    Circle,
    /// A filled disc.
    Disc,
}

/// Fills exactly the pixels of `rect`.
pub fn fill_rect(image: &mut RgbaImage, rect: Rect, color: [u8; 4]) {
    let x1 = rect.x.saturating_add(rect.width.min(i32::MAX as u32) as i32);
    let y1 = rect.y.saturating_add(rect.height.min(i32::MAX as u32) as i32);
    for y in rect.y.max(0)..y1.min(image.height as i32) {
        for x in rect.x.max(0)..x1.min(image.width as i32) {
            blend(image, x, y, color, 1.0);
        }
    }
}

/// Draws the outline of `rect` inside its pixels, `width_px` whole pixels thick.
pub fn stroke_rect(image: &mut RgbaImage, rect: Rect, width_px: u32, color: [u8; 4]) {
    let t = width_px.min(rect.width.div_ceil(2)).min(rect.height.div_ceil(2));
    if t == 0 {
        return;
    }
    let (w, h) = (rect.width, rect.height);
    fill_rect(image, Rect::new(rect.x, rect.y, w, t), color);
    fill_rect(image, Rect::new(rect.x, rect.y + (h - t) as i32, w, t), color);
    fill_rect(image, Rect::new(rect.x, rect.y + t as i32, t, h.saturating_sub(2 * t)), color);
    fill_rect(image, Rect::new(rect.x + (w - t) as i32, rect.y + t as i32, t, h.saturating_sub(2 * t)), color);
}

/// Distance from `p` to the segment `a`-`b`.
fn distance_to_segment(p: Vec2, a: Vec2, b: Vec2) -> f32 {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 { ((p - a).dot(ab) / len2).clamp(0.0, 1.0) } else { 0.0 };
    (p - (a + ab * t)).length()
}

/// Adds the coverage of a round-capped segment `width_px` wide (1 px anti-aliasing ramp).
fn cover_segment(cov: &mut Coverage, a: Vec2, b: Vec2, width_px: f32) {
    let r = width_px * 0.5 + 0.5;
    let lo = a.min(b) - Vec2::splat(r);
    let hi = a.max(b) + Vec2::splat(r);
    let (wx0, wy0, wx1, wy1) = cov.window();
    for y in (lo.y.floor() as i32).max(wy0)..(hi.y.ceil() as i32).min(wy1) {
        for x in (lo.x.floor() as i32).max(wx0)..(hi.x.ceil() as i32).min(wx1) {
            let d = distance_to_segment(Vec2::new(x as f32 + 0.5, y as f32 + 0.5), a, b);
            cov.max(x, y, (width_px * 0.5 + 0.5 - d).clamp(0.0, 1.0));
        }
    }
}

fn coverage_for(image: &RgbaImage, points: &[Vec2], pad: f32) -> Option<Coverage> {
    let first = *points.first()?;
    let (lo, hi) = points.iter().fold((first, first), |(lo, hi), p| (lo.min(*p), hi.max(*p)));
    if !(lo.is_finite() && hi.is_finite()) {
        return None;
    }
    let (lo, hi) = (lo - Vec2::splat(pad), hi + Vec2::splat(pad));
    Some(Coverage::new(image, lo.x.floor() as i32, lo.y.floor() as i32, hi.x.ceil() as i32 + 1, hi.y.ceil() as i32 + 1))
}

/// An anti-aliased line from `a` to `b`, `width_px` wide, round caps.
pub fn draw_line(image: &mut RgbaImage, a: Vec2, b: Vec2, width_px: f32, color: [u8; 4]) {
    draw_polyline(image, &[a, b], width_px, color);
}

/// An anti-aliased polyline through `points`; joints are blended once.
pub fn draw_polyline(image: &mut RgbaImage, points: &[Vec2], width_px: f32, color: [u8; 4]) {
    let Some(mut cov) = coverage_for(image, points, width_px * 0.5 + 1.0) else { return };
    if points.len() == 1 {
        cover_segment(&mut cov, points[0], points[0], width_px);
    }
    for pair in points.windows(2) {
        cover_segment(&mut cov, pair[0], pair[1], width_px);
    }
    cov.blend_into(image, color);
}

/// The outline of the closed polygon through `points`.
pub fn stroke_polygon(image: &mut RgbaImage, points: &[Vec2], width_px: f32, color: [u8; 4]) {
    let mut closed = points.to_vec();
    if let Some(first) = points.first() {
        closed.push(*first);
    }
    draw_polyline(image, &closed, width_px, color);
}

/// Fills the polygon through `points` (non-zero winding), anti-aliased: exact coverage along x,
/// 4 sub-rows per pixel along y. A polygon on whole-pixel corners covers exactly its pixels.
pub fn fill_polygon(image: &mut RgbaImage, points: &[Vec2], color: [u8; 4]) {
    if points.len() < 3 {
        return;
    }
    let Some(mut cov) = coverage_for(image, points, 0.0) else { return };
    let (wx0, wy0, wx1, wy1) = cov.window();
    let mut crossings: Vec<(f32, i32)> = Vec::new();
    for row in wy0..wy1 {
        for sub in 0..POLYGON_SUBROWS {
            let y = row as f32 + (sub as f32 + 0.5) / POLYGON_SUBROWS as f32;
            crossings.clear();
            for (i, a) in points.iter().enumerate() {
                let b = points[(i + 1) % points.len()];
                let (lo, hi, dir) = if a.y < b.y { (*a, b, 1) } else { (b, *a, -1) };
                if y >= lo.y && y < hi.y {
                    crossings.push((lo.x + (y - lo.y) / (hi.y - lo.y) * (hi.x - lo.x), dir));
                }
            }
            crossings.sort_by(|p, q| p.0.total_cmp(&q.0));
            let mut winding = 0;
            for k in 0..crossings.len().saturating_sub(1) {
                winding += crossings[k].1;
                if winding == 0 {
                    continue;
                }
                let (xa, xb) = (crossings[k].0.max(wx0 as f32), crossings[k + 1].0.min(wx1 as f32));
                for px in (xa.floor() as i32)..(xb.ceil() as i32) {
                    let overlap = xb.min(px as f32 + 1.0) - xa.max(px as f32);
                    cov.add(px, row, overlap.max(0.0) / POLYGON_SUBROWS as f32);
                }
            }
        }
    }
    cov.blend_into(image, color);
}

/// A marker of `size_px` (full extent) centred on `center`.
pub fn draw_marker(image: &mut RgbaImage, center: Vec2, marker: Marker, size_px: f32, color: [u8; 4]) {
    let h = size_px * 0.5;
    let line_px = (size_px / 8.0).max(1.0);
    match marker {
        Marker::Cross => {
            let Some(mut cov) = coverage_for(image, &[center], h + line_px) else { return };
            cover_segment(&mut cov, center - Vec2::new(h, 0.0), center + Vec2::new(h, 0.0), line_px);
            cover_segment(&mut cov, center - Vec2::new(0.0, h), center + Vec2::new(0.0, h), line_px);
            cov.blend_into(image, color);
        }
        Marker::DiagonalCross => {
            let Some(mut cov) = coverage_for(image, &[center], h + line_px) else { return };
            let d = h * std::f32::consts::FRAC_1_SQRT_2;
            cover_segment(&mut cov, center - Vec2::new(d, d), center + Vec2::new(d, d), line_px);
            cover_segment(&mut cov, center - Vec2::new(d, -d), center + Vec2::new(d, -d), line_px);
            cov.blend_into(image, color);
        }
        Marker::Circle | Marker::Disc => {
            let Some(mut cov) = coverage_for(image, &[center], h + line_px) else { return };
            let (wx0, wy0, wx1, wy1) = cov.window();
            for y in wy0..wy1 {
                for x in wx0..wx1 {
                    let d = (Vec2::new(x as f32 + 0.5, y as f32 + 0.5) - center).length();
                    let c = match marker {
                        Marker::Disc => h + 0.5 - d,
                        _ => line_px * 0.5 + 0.5 - (d - h + line_px * 0.5).abs(),
                    };
                    cov.max(x, y, c.clamp(0.0, 1.0));
                }
            }
            cov.blend_into(image, color);
        }
    }
}
