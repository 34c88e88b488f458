//! Pictures of an object map: a top view over the LiDAR (coloured by height) and an oblique 3D view,
//! each object a class-coloured marker labelled with its class, id and observation count.

use std::path::PathBuf;

use georay_render::overlay::{draw_legend, Legend, Rect};
use georay_render::{ColorMap, PointCloudRenderer, PointColors, PointScene, RgbaImage, View};
use glam::{DVec3, Vec2, Vec3};

use super::draw::{draw_label, draw_point_marker, font, render_error, WHITE};
use crate::gpu::GpuContext;
use crate::io::open_point_cloud;
use crate::objects::object_map::MapObject;
use crate::Result;

/// At most this many LiDAR points are drawn (every k-th beyond it).
pub const MAX_VIEW_POINTS: usize = 1_500_000;
/// Size of both views, pixels.
pub const VIEW_SIZE_PX: [u32; 2] = [1600, 900];

/// Marker colour of a class (unconfirmed objects grey).
pub fn class_color(class: &str, confirmed: bool) -> [u8; 4] {
    if !confirmed {
        return [170, 170, 170, 255];
    }
    match class.to_ascii_lowercase().as_str() {
        "tree" => [0, 200, 60, 255],
        "pole" => [0, 220, 255, 255],
        "traffic_light" => [255, 60, 60, 255],
        "hydrant" => [255, 140, 0, 255],
        "car" | "van" | "truck" => [255, 0, 255, 255],
        _ => [255, 230, 0, 255],
    }
}

/// Every `stride`-th point of `files` (stride from the total count), as mapping-frame positions.
pub fn lidar_sample(files: &[PathBuf], max_points: usize) -> Result<Vec<DVec3>> {
    let mut total = 0u64;
    for f in files {
        total += open_point_cloud(f)?.point_count();
    }
    let stride = (total as usize).div_ceil(max_points.max(1)).max(1);
    let (mut out, mut seen) = (Vec::new(), 0usize);
    for f in files {
        let mut reader = open_point_cloud(f)?;
        while let Some(chunk) = reader.next_chunk(1 << 20)? {
            for p in &chunk.positions_m {
                if seen % stride == 0 {
                    out.push(*p);
                }
                seen += 1;
            }
        }
    }
    Ok(out)
}

fn label(o: &MapObject) -> String {
    format!("{} {} ({}x)", o.class, o.id, o.observations)
}

fn height_range(points: &[DVec3]) -> (f32, f32) {
    let mut z: Vec<f64> = points.iter().map(|p| p.z).collect();
    z.sort_by(f64::total_cmp);
    let at = |q: f64| z.get(((z.len().saturating_sub(1)) as f64 * q) as usize).copied().unwrap_or(0.0) as f32;
    let (a, b) = (at(0.02), at(0.98));
    (a, b.max(a + 0.1))
}

fn draw_objects(image: &mut RgbaImage, view: &View, objects: &[MapObject], origin: DVec3, title: &str) -> Result<()> {
    let font = font()?;
    let mut placed: Vec<Rect> = Vec::new();
    for o in objects {
        let Some((px, _)) = view.project_px((o.position_world - origin).as_vec3()) else { continue };
        let color = class_color(&o.class, o.confirmed);
        draw_point_marker(image, px, 6.0, color);
        let text = label(o);
        // Labels stack upwards until they clear the ones already placed.
        let mut at = Vec2::new(px.x + 8.0, px.y - 20.0);
        for _ in 0..8 {
            let (w, h) = font.measure(&text, super::draw::TEXT_PX);
            let r = Rect::new(at.x as i32 - 2, at.y as i32 - 2, w as u32 + 4, h as u32 + 4);
            if !placed.iter().any(|p| overlap(p, &r)) {
                break;
            }
            at.y -= h + 4.0;
        }
        placed.push(draw_label(image, &font, &text, at, color));
    }
    draw_label(image, &font, title, Vec2::new(6.0, 6.0), WHITE);
    Ok(())
}

fn overlap(a: &Rect, b: &Rect) -> bool {
    a.x < b.x + b.width as i32
        && b.x < a.x + a.width as i32
        && a.y < b.y + b.height as i32
        && b.y < a.y + a.height as i32
}

fn render_points(ctx: &GpuContext, points: &[DVec3], origin: DVec3, view: &View) -> Result<(RgbaImage, (f32, f32))> {
    let positions: Vec<[f32; 3]> = points.iter().map(|p| (*p - origin).as_vec3().to_array()).collect();
    // Heights as the mapping frame states them (the legend's values).
    let values: Vec<f32> = points.iter().map(|p| p.z as f32).collect();
    let (lo, hi) = height_range(points);
    let colors = PointColors::Scalar { values: &values, map: ColorMap::Viridis, min: lo, max: hi };
    let renderer = PointCloudRenderer::new(&ctx.device);
    let image = renderer
        .render(&ctx.device, &ctx.queue, &PointScene { positions: &positions, colors }, view)
        .map_err(render_error)?;
    Ok((image, (lo, hi)))
}

fn legend(image: &mut RgbaImage, range: (f32, f32)) -> Result<()> {
    let font = font()?;
    let legend = Legend {
        map: ColorMap::Viridis,
        min: range.0,
        max: range.1,
        decimals: 1,
        unit: " m".into(),
        title: Some("height".into()),
        ..Legend::default()
    };
    let bar = Rect::new(image.width as i32 - 70, 40, 16, 200);
    draw_legend(image, &font, &legend, bar);
    Ok(())
}

/// The extent to frame: the objects, or the points when there is no object.
fn frame_of(objects: &[MapObject], points: &[DVec3]) -> (DVec3, DVec3) {
    let list: Vec<DVec3> =
        if objects.is_empty() { points.to_vec() } else { objects.iter().map(|o| o.position_world).collect() };
    list.iter().fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(a, b), p| (a.min(*p), b.max(*p)))
}

/// Top view: the LiDAR seen from above (orthographic, north up), objects labelled.
pub fn render_top_view(ctx: &GpuContext, points: &[DVec3], objects: &[MapObject], title: &str) -> Result<RgbaImage> {
    let (lo, hi) = frame_of(objects, points);
    let (lo, hi) = (lo - DVec3::splat(10.0), hi + DVec3::splat(10.0));
    let origin = 0.5 * (lo + hi);
    let [w, h] = VIEW_SIZE_PX;
    let metres_per_px = ((hi.x - lo.x) / f64::from(w)).max((hi.y - lo.y) / f64::from(h)) as f32;
    let (z0, z1) = points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.z), b.max(p.z)));
    let (z0, z1) = if z0.is_finite() { (z0, z1) } else { (origin.z - 1.0, origin.z + 1.0) };
    let view = View::top_orthographic(w, h, Vec2::ZERO, metres_per_px, (z0 - origin.z) as f32, (z1 - origin.z) as f32);
    finish(ctx, view, points, objects, origin, title)
}

/// 3D view: from south of the objects' extent, above, looking at its centre.
pub fn render_3d_view(ctx: &GpuContext, points: &[DVec3], objects: &[MapObject], title: &str) -> Result<RgbaImage> {
    let (lo, hi) = frame_of(objects, points);
    let origin = 0.5 * (lo + hi);
    let size = (hi - lo).truncate().length().max(10.0) as f32;
    let [w, h] = VIEW_SIZE_PX;
    let eye = Vec3::new(-0.25 * size, -0.55 * size, 0.35 * size);
    let view = View::look_at(w, h, eye, Vec3::ZERO, Vec3::Z, 50f32.to_radians());
    finish(ctx, view, points, objects, origin, title)
}

/// Points, objects, labels and the legend in `view`.
fn finish(
    ctx: &GpuContext,
    mut view: View,
    points: &[DVec3],
    objects: &[MapObject],
    origin: DVec3,
    title: &str,
) -> Result<RgbaImage> {
    view.point_size_px = 2.0;
    view.background = [25, 25, 30, 255];
    let (mut image, range) = render_points(ctx, points, origin, &view)?;
    draw_objects(&mut image, &view, objects, origin, title)?;
    legend(&mut image, range)?;
    Ok(image)
}
