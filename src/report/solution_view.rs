//! The 3D view of an intersection: the LiDAR points around the solution, seen from behind the
//! cameras that measured it, intensity through a colour map, the solution marked and labelled.

use std::path::{Path, PathBuf};

use georay_render::overlay::{draw_legend, Legend, Rect};
use georay_render::{ColorMap, PointCloudRenderer, PointColors, PointScene, RgbaImage, View};
use glam::{DVec3, Vec2, Vec3};
use serde::Serialize;

use super::draw::{draw_label, font, mark_labelled, render_error, save_png, MAGENTA, WHITE};
use crate::fusion::image_catalog::ImageCatalog;
use crate::fusion::intersect::Intersection;
use crate::gpu::GpuContext;
use crate::Result;

/// LiDAR points within this distance of the solution go into the 3D view, metres.
pub const VIEW_RADIUS_M: f64 = 30.0;
/// The 3D view's eye sits this far behind the solution (and 0.6 times that above), metres.
pub const VIEW_DISTANCE_M: f32 = 18.0;
/// The 3D view's size, pixels.
pub const VIEW_SIZE_PX: [u32; 2] = [1280, 720];

/// What [`write_solution_view`] wrote.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SolutionViewFile {
    /// The PNG.
    pub png: PathBuf,
    /// Where the solution landed (overlay pixels), when in front of the eye.
    pub solution_px: Option<[f32; 2]>,
    /// The label's box: x, y, width, height (pixels).
    pub label_box: [i32; 4],
}

/// Draws `result`'s 3D view on `ctx` into `png`: the points of `lidar` within [`VIEW_RADIUS_M`]
/// of the solution, seen from [`VIEW_DISTANCE_M`] behind it along the direction from the mean
/// centre of the measuring cameras to the solution.
pub fn write_solution_view(
    ctx: &GpuContext,
    lidar: &Path,
    catalog: &ImageCatalog,
    result: &Intersection,
    png: &Path,
) -> Result<SolutionViewFile> {
    let solution = result.point_in_world;
    let points = read_points_near(lidar, solution, VIEW_RADIUS_M)?;
    let centres: Vec<DVec3> = result
        .rays
        .iter()
        .filter_map(|r| catalog.find(&r.camera, &r.image))
        .map(|i| catalog.images[i].center_in_world)
        .collect();
    let mean = centres.iter().copied().sum::<DVec3>() / centres.len().max(1) as f64;
    let toward = (solution - mean).as_vec3();
    let label = format!("solution ({:.2}, {:.2}, {:.2})", solution.x, solution.y, solution.z);
    let renderer = PointCloudRenderer::new(&ctx.device);
    let view = render_solution_view(
        &renderer,
        &ctx.device,
        &ctx.queue,
        &points,
        toward,
        VIEW_DISTANCE_M,
        VIEW_SIZE_PX,
        &label,
    )?;
    save_png(png, &view.image)?;
    let l = view.label;
    Ok(SolutionViewFile {
        png: png.to_path_buf(),
        solution_px: view.solution_px.map(|p| p.to_array()),
        label_box: [l.x, l.y, l.width as i32, l.height as i32],
    })
}

/// LiDAR points near a solution, relative to it (the local origin).
#[derive(Debug, Clone, Default)]
pub struct NearPoints {
    /// Positions minus the origin, metres.
    pub positions_local: Vec<[f32; 3]>,
    /// Intensity per point, when the file has it.
    pub intensity: Option<Vec<f32>>,
}

/// Streams `path` and keeps the points within `radius_m` of `origin`.
pub fn read_points_near(path: &Path, origin: DVec3, radius_m: f64) -> Result<NearPoints> {
    let mut reader = crate::io::open_point_cloud(path)?;
    let mut near = NearPoints::default();
    let mut intensity = Vec::new();
    let mut has_intensity = true;
    while let Some(chunk) = reader.next_chunk(1 << 20)? {
        has_intensity &= chunk.intensity.is_some();
        for (i, p) in chunk.positions_m.iter().enumerate() {
            let d = *p - origin;
            if d.length_squared() <= radius_m * radius_m {
                near.positions_local.push(d.as_vec3().to_array());
                let value = chunk.intensity.as_ref().and_then(|v| v.get(i)).copied().unwrap_or(0);
                intensity.push(f32::from(value));
            }
        }
    }
    near.intensity = has_intensity.then_some(intensity);
    Ok(near)
}

/// A rendered 3D view and where the solution landed in it.
#[derive(Debug, Clone)]
pub struct SolutionView {
    /// The picture.
    pub image: RgbaImage,
    /// The solution's pixel (overlay coordinates), when in front of the eye.
    pub solution_px: Option<Vec2>,
    /// The label's box.
    pub label: Rect,
}

/// Renders `points` (local frame, origin = the solution) in perspective from above and behind:
/// the eye sits `distance_m` back along `-toward` (horizontal) and half that up, looking at the
/// origin; intensity through a colour map with a legend; the solution marked and labelled.
#[allow(clippy::too_many_arguments)]
pub fn render_solution_view(
    renderer: &PointCloudRenderer,
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    points: &NearPoints,
    toward: Vec3,
    distance_m: f32,
    size_px: [u32; 2],
    label: &str,
) -> Result<SolutionView> {
    let horizontal = Vec3::new(toward.x, toward.y, 0.0).try_normalize().unwrap_or(Vec3::X);
    let eye = -horizontal * distance_m + Vec3::Z * distance_m * 0.6;
    let mut view = View::look_at(size_px[0], size_px[1], eye, Vec3::ZERO, Vec3::Z, 50f32.to_radians());
    view.point_size_px = 2.0;
    view.background = [20, 22, 28, 255];
    view.eye_dome = Some(Default::default());
    let (lo, hi) = points.intensity.as_deref().map_or((0.0, 1.0), intensity_range);
    let colors = match &points.intensity {
        Some(values) => PointColors::Scalar { values, map: ColorMap::Turbo, min: lo, max: hi },
        None => PointColors::Uniform([200, 200, 200, 255]),
    };
    let scene = PointScene { positions: &points.positions_local, colors };
    let mut image = renderer.render(device, queue, &scene, &view).map_err(render_error)?;
    let font = font()?;
    let solution_px = view.project_px(Vec3::ZERO).map(|(px, _)| px);
    let mut label_box = Rect::default();
    if let Some(px) = solution_px {
        label_box = mark_labelled(&mut image, &font, px, MAGENTA, label);
    }
    if points.intensity.is_some() {
        let legend = Legend { min: lo, max: hi, decimals: 0, title: Some("intensity".into()), ..Default::default() };
        let bar = Rect::new(image.width as i32 - 70, 40, 14, (image.height / 3).max(20));
        draw_legend(&mut image, &font, &legend, bar);
    }
    let caption = format!("{} LiDAR points around the solution", points.positions_local.len());
    draw_label(&mut image, &font, &caption, Vec2::splat(4.0), WHITE);
    Ok(SolutionView { image, solution_px, label: label_box })
}

/// 2nd and 98th percentiles (so a few bright returns do not wash the map out).
pub fn intensity_range(values: &[f32]) -> (f32, f32) {
    let mut sorted: Vec<f32> = values.iter().copied().filter(|v| v.is_finite()).collect();
    if sorted.is_empty() {
        return (0.0, 1.0);
    }
    sorted.sort_by(f32::total_cmp);
    let at = |q: f64| sorted[((sorted.len() - 1) as f64 * q).round() as usize];
    let (lo, hi) = (at(0.02), at(0.98));
    if hi > lo {
        (lo, hi)
    } else {
        (lo, lo + 1.0)
    }
}
