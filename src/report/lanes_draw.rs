//! Drawing lane ROIs into camera images: 3D segments projected through the full camera model
//! (sampled, so a straight segment curves under distortion), clipped at the image border and behind
//! the camera by bisection; width classes and their legend in feet and metres.

use georay_render::overlay::{draw_line, draw_polyline, fill_rect, Font, Rect};
use georay_render::RgbaImage;
use glam::{DVec2, DVec3, Vec2};

use super::draw::{draw_label, overlay_px, CYAN, GREEN, MAGENTA, RED, TEXT_PX, WHITE, YELLOW};
use crate::camera::Camera;
use crate::geometry::Pose;

/// Scale-bar colour of 11-12 ft.
pub const BLUE: [u8; 4] = [40, 110, 255, 255];
/// Scale-bar colour of 12 ft and wider.
pub const GREY: [u8; 4] = [200, 200, 200, 255];
/// A segment is sampled at least this finely along its length, metres.
const SAMPLE_STEP_M: f64 = 0.05;
/// Bisection steps that place a clipped end on the border.
const BISECTIONS: usize = 20;
pub const FOOT_M: f64 = 0.3048;

/// A width class of the scale bars.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WidthClass {
    /// Lower and upper bound, feet (upper infinite for the last).
    pub range_ft: [f64; 2],
    pub color: [u8; 4],
}

/// Red 0-9 ft, green 9-10 ft, yellow 10-11 ft, blue 11-12 ft (as I-LIVE draws them), grey 12 ft+.
pub const WIDTH_CLASSES: [WidthClass; 5] = [
    WidthClass { range_ft: [0.0, 9.0], color: RED },
    WidthClass { range_ft: [9.0, 10.0], color: GREEN },
    WidthClass { range_ft: [10.0, 11.0], color: YELLOW },
    WidthClass { range_ft: [11.0, 12.0], color: BLUE },
    WidthClass { range_ft: [12.0, f64::INFINITY], color: GREY },
];

/// The class of a width in metres.
pub fn width_class(width_m: f64) -> &'static WidthClass {
    let ft = width_m / FOOT_M;
    WIDTH_CLASSES.iter().find(|c| ft < c.range_ft[1]).unwrap_or(&WIDTH_CLASSES[4])
}

/// "10.2 ft / 3.11 m".
pub fn width_label(width_m: f64) -> String {
    format!("{:.1} ft / {:.2} m", width_m / FOOT_M, width_m)
}

/// The pixel of a mapping-frame point, or None (behind the camera, outside the image or domain).
pub fn pixel_of(camera: &Camera, camera_from_world: &Pose, p: DVec3) -> Option<DVec2> {
    camera.project(camera_from_world.transform_point(p)).ok().map(|ip| ip.pixel)
}

/// The visible runs of segment a-b in the image: pixels of points sampled along it through the
/// camera model; where the projection starts or stops (border, behind the camera, model domain)
/// the end is found by bisection, so lines stop on the border.
pub fn project_segment(camera: &Camera, camera_from_world: &Pose, a: DVec3, b: DVec3) -> Vec<Vec<DVec2>> {
    let n = ((a.distance(b) / SAMPLE_STEP_M).ceil() as usize).clamp(8, 2000);
    let at = |t: f64| pixel_of(camera, camera_from_world, a.lerp(b, t));
    let edge = |good: f64, bad: f64| {
        let (mut g, mut b) = (good, bad);
        for _ in 0..BISECTIONS {
            let m = 0.5 * (g + b);
            if at(m).is_some() {
                g = m;
            } else {
                b = m;
            }
        }
        at(g)
    };
    let mut runs: Vec<Vec<DVec2>> = Vec::new();
    let mut current: Vec<DVec2> = Vec::new();
    let mut prev: Option<(f64, bool)> = None;
    for k in 0..=n {
        let t = k as f64 / n as f64;
        let px = at(t);
        match (prev, px) {
            (Some((pt, false)), Some(p)) => {
                current.extend(edge(t, pt));
                current.push(p);
            }
            (_, Some(p)) => current.push(p),
            (Some((pt, true)), None) => {
                current.extend(edge(pt, t));
                runs.push(std::mem::take(&mut current));
            }
            (_, None) => {}
        }
        prev = Some((t, px.is_some()));
    }
    if current.len() >= 2 {
        runs.push(current);
    }
    runs.retain(|r| r.len() >= 2);
    runs
}

/// Draw segment a-b through the camera (its visible runs), on a dark outline.
pub fn draw_segment(
    image: &mut RgbaImage,
    camera: &Camera,
    camera_from_world: &Pose,
    a: DVec3,
    b: DVec3,
    width_px: f32,
    color: [u8; 4],
) -> Vec<Vec<DVec2>> {
    let runs = project_segment(camera, camera_from_world, a, b);
    for run in &runs {
        let pts: Vec<Vec2> = run.iter().map(|&p| overlay_px(p)).collect();
        draw_polyline(image, &pts, width_px + 2.0, [0, 0, 0, 160]);
        draw_polyline(image, &pts, width_px, color);
    }
    runs
}

/// A centerline point: a filled dot, cyan when measured, magenta when interpolated.
pub fn draw_centerline_point(image: &mut RgbaImage, pixel: DVec2, measured: bool) {
    let c = overlay_px(pixel);
    let color = if measured { CYAN } else { MAGENTA };
    fill_rect(image, Rect::new(c.x as i32 - 3, c.y as i32 - 3, 7, 7), [0, 0, 0, 200]);
    fill_rect(image, Rect::new(c.x as i32 - 2, c.y as i32 - 2, 5, 5), color);
}

/// The key: start/end pairs, point kinds and the width classes in ft and m (top right).
pub fn draw_lanes_legend(image: &mut RgbaImage, font: &Font) -> Rect {
    let rows: Vec<(String, [u8; 4])> = [
        ("start pair".to_string(), YELLOW),
        ("end pair".to_string(), GREEN),
        ("centerline measured".to_string(), CYAN),
        ("centerline interpolated".to_string(), MAGENTA),
    ]
    .into_iter()
    .chain(WIDTH_CLASSES.iter().map(|c| {
        let label = if c.range_ft[1].is_finite() {
            format!(
                "width {:.0}-{:.0} ft ({:.2}-{:.2} m)",
                c.range_ft[0],
                c.range_ft[1],
                c.range_ft[0] * FOOT_M,
                c.range_ft[1] * FOOT_M
            )
        } else {
            format!("width {:.0}+ ft ({:.2}+ m)", c.range_ft[0], c.range_ft[0] * FOOT_M)
        };
        (label, c.color)
    }))
    .collect();
    let w = rows.iter().map(|(t, _)| font.measure(t, TEXT_PX).0).fold(0.0, f32::max) + 30.0;
    let line_h = TEXT_PX + 5.0;
    let h = rows.len() as f32 * line_h + 8.0;
    let x0 = image.width as f32 - w - 6.0;
    // Below the title line.
    let y0 = TEXT_PX + 14.0;
    let rect = Rect::new(x0 as i32, y0 as i32, w as u32, h as u32);
    fill_rect(image, rect, [0, 0, 0, 170]);
    for (k, (text, color)) in rows.iter().enumerate() {
        let y = y0 + 4.0 + k as f32 * line_h;
        draw_line(image, Vec2::new(x0 + 5.0, y + 0.5 * TEXT_PX), Vec2::new(x0 + 22.0, y + 0.5 * TEXT_PX), 4.0, *color);
        draw_label(image, font, text, Vec2::new(x0 + 26.0, y), WHITE);
    }
    rect
}
