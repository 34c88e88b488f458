//! The 3D view of one plot on one date: its LiDAR points (all platforms of the date), coloured by
//! height above the plot's ground, seen obliquely, with the plot boundary drawn in blue.

use std::path::PathBuf;

use georay_render::overlay::{draw_legend, draw_polyline, Legend, Rect};
use georay_render::{ColorMap, PointCloudRenderer, PointColors, PointScene, RgbaImage, View};
use glam::{DVec2, DVec3, Vec2, Vec3};

use super::draw::{draw_label, font, render_error, WHITE};
use super::plots_snapshots::{BLUE, BOUNDARY_WIDTH_PX};
use crate::apps::plots::polygon::bounds;
use crate::gpu::GpuContext;
use crate::io::open_point_cloud;
use crate::Result;

/// Points within this distance outside the plot's bounds are drawn too, metres.
pub const VIEW_MARGIN_M: f64 = 1.0;
/// At most this many points are drawn (every k-th beyond it).
pub const MAX_VIEW_POINTS: usize = 300_000;
/// Size of the 3D view, pixels.
pub const VIEW3D_SIZE_PX: [u32; 2] = [960, 640];
/// Colour scale top, metres above ground (fixed so dates compare).
pub const HEIGHT_SCALE_M: f32 = 1.5;

/// Points of `files` within the plot's bounds plus [`VIEW_MARGIN_M`], relative to `origin`
/// (streamed; every `stride`-th kept once more than [`MAX_VIEW_POINTS`] are in reach).
pub fn points_near_plot(files: &[PathBuf], ring_m: &[DVec2], origin: DVec3) -> Result<Vec<[f32; 3]>> {
    let (lo, hi) = bounds(ring_m);
    let (lo, hi) = (lo - DVec2::splat(VIEW_MARGIN_M), hi + DVec2::splat(VIEW_MARGIN_M));
    let mut out = Vec::new();
    for path in files {
        let mut reader = open_point_cloud(path)?;
        while let Some(chunk) = reader.next_chunk(1 << 20)? {
            for p in &chunk.positions_m {
                if p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y {
                    out.push((*p - origin).as_vec3().to_array());
                }
            }
        }
    }
    if out.len() > MAX_VIEW_POINTS {
        let stride = out.len().div_ceil(MAX_VIEW_POINTS);
        out = out.into_iter().step_by(stride).collect();
    }
    Ok(out)
}

/// Renders the points (relative to the plot's ground centre) and the boundary `ring_local`
/// (same origin, z = 0) from the south-west, above.
pub fn render_plot_view(
    ctx: &GpuContext,
    points: &[[f32; 3]],
    ring_local: &[Vec3],
    caption: &str,
) -> Result<RgbaImage> {
    let (lo, hi) = ring_local.iter().fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |a, p| (a.0.min(*p), a.1.max(*p)));
    let size = (hi - lo).truncate().length().max(1.0);
    let eye = Vec3::new(-0.55 * size, -0.75 * size, 0.65 * size);
    let mut view =
        View::look_at(VIEW3D_SIZE_PX[0], VIEW3D_SIZE_PX[1], eye, Vec3::new(0.0, 0.0, 0.2), Vec3::Z, 50f32.to_radians());
    view.point_size_px = 2.0;
    view.background = [20, 22, 28, 255];
    view.eye_dome = Some(Default::default());
    let heights: Vec<f32> = points.iter().map(|p| p[2]).collect();
    let colors = PointColors::Scalar { values: &heights, map: ColorMap::Turbo, min: 0.0, max: HEIGHT_SCALE_M };
    let renderer = PointCloudRenderer::new(&ctx.device);
    let mut image = renderer
        .render(&ctx.device, &ctx.queue, &PointScene { positions: points, colors }, &view)
        .map_err(render_error)?;
    // The boundary: each edge sampled, drawn where in front of the eye.
    let n = ring_local.len();
    let mut run: Vec<Vec2> = Vec::new();
    for i in 0..n {
        let (a, b) = (ring_local[i], ring_local[(i + 1) % n]);
        for k in 0..=32 {
            match view.project_px(a + (b - a) * (k as f32 / 32.0)) {
                Some((px, _)) => run.push(px),
                None => {
                    draw_polyline(&mut image, &run, BOUNDARY_WIDTH_PX, BLUE);
                    run.clear();
                }
            }
        }
    }
    draw_polyline(&mut image, &run, BOUNDARY_WIDTH_PX + 0.5, BLUE);
    let font = font()?;
    let legend = Legend {
        min: 0.0,
        max: HEIGHT_SCALE_M,
        decimals: 1,
        title: Some("height above ground, m".into()),
        ..Default::default()
    };
    let bar = Rect::new(image.width as i32 - 190, 40, 14, image.height / 3);
    draw_legend(&mut image, &font, &legend, bar);
    draw_label(&mut image, &font, caption, Vec2::splat(4.0), WHITE);
    Ok(image)
}
