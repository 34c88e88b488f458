//! Lane ROI snapshots as I-LIVE draws them: in every image that sees the ROI, the start pair in
//! yellow, the end pair in green, centerline points cyan (measured) or magenta (interpolated) and
//! width scale bars every 3 m coloured by width class, labelled in ft and m, with a legend; and a
//! 3D view of the LiDAR around the ROI with its polygon in red.

use georay_render::overlay::{draw_polyline, fill_rect, Rect};
use georay_render::{ColorMap, PointCloudRenderer, PointColors, PointScene, RgbaImage, View};
use glam::{DVec2, DVec3, Vec2, Vec3};

use super::draw::{draw_label, font, load_image, overlay_px, render_error, CYAN, GREEN, MAGENTA, RED, WHITE, YELLOW};
use super::lanes_draw::{draw_centerline_point, draw_lanes_legend, draw_segment, width_class, width_label};
use super::solution_view::{intensity_range, NearPoints};
use crate::apps::lanes::rois::Roi;
use crate::apps::lanes::visibility::RoiView;
use crate::fusion::image_catalog::ImageCatalog;
use crate::gpu::GpuContext;
use crate::{Error, Result};

/// Scale bars are drawn every this far along the ROI, metres.
pub const BAR_SPACING_M: f64 = 3.0;
/// Labels go only on bars at least this long in the image, pixels.
const LABEL_MIN_BAR_PX: f64 = 60.0;
/// Size of the 3D view, pixels.
pub const VIEW_3D_SIZE_PX: [u32; 2] = [1280, 720];

/// Indices of the centerline pairs that carry a scale bar: the first, then the first pair at or
/// past every further [`BAR_SPACING_M`] along the lane's centre.
pub fn bar_indices(roi: &Roi) -> Vec<usize> {
    let mut out = Vec::new();
    let mut along = 0.0;
    let mut next = 0.0;
    let mut prev: Option<DVec3> = None;
    for (k, p) in roi.centerline.iter().enumerate() {
        let c = (DVec3::from_array(p.left) + DVec3::from_array(p.right)) * 0.5;
        if let Some(q) = prev {
            along += c.distance(q);
        }
        prev = Some(c);
        if along >= next - 1e-9 {
            out.push(k);
            next += BAR_SPACING_M;
        }
    }
    out
}

/// One image's snapshot of `roi` (`view` says which image and which points are visible).
pub fn draw_roi_in_image(catalog: &ImageCatalog, roi: &Roi, view: &RoiView) -> Result<RgbaImage> {
    let image_info = &catalog.images[view.image_index];
    let cam = &catalog.cameras[image_info.camera_index];
    let mut image = load_image(&cam.images_dir.join(&view.image), 1.0)?;
    let font = font()?;
    let (camera, pose) = (&cam.camera, &image_info.camera_from_world);
    let p3 = DVec3::from_array;
    let mut labels: Vec<Rect> = Vec::new();
    for k in bar_indices(roi) {
        let pair = &roi.centerline[k];
        let width_m = pair.width_m();
        let runs =
            draw_segment(&mut image, camera, pose, p3(pair.left), p3(pair.right), 3.0, width_class(width_m).color);
        let longest = runs.iter().max_by_key(|r| r.len());
        if let Some(run) = longest {
            let length_px: f64 = run.windows(2).map(|w| w[0].distance(w[1])).sum();
            let mid = run[run.len() / 2];
            let text = width_label(width_m);
            let (w, h) = font.measure(&text, super::draw::TEXT_PX);
            let at = overlay_px(mid + DVec2::new(6.0, -22.0));
            let rect = Rect::new(at.x as i32 - 2, at.y as i32 - 2, w as u32 + 4, h as u32 + 4);
            if length_px >= LABEL_MIN_BAR_PX && !labels.iter().any(|r| overlaps(r, &rect)) {
                labels.push(draw_label(&mut image, &font, &text, at, WHITE));
            }
        }
    }
    draw_segment(&mut image, camera, pose, p3(roi.start_pair[0]), p3(roi.start_pair[1]), 3.0, YELLOW);
    draw_segment(&mut image, camera, pose, p3(roi.end_pair[0]), p3(roi.end_pair[1]), 3.0, GREEN);
    for (k, px) in view.pixels.iter().enumerate() {
        if let Some(px) = px {
            draw_centerline_point(&mut image, *px, roi.centerline[k / 2].measured);
        }
    }
    draw_lanes_legend(&mut image, &font);
    let title = format!(
        "ROI {} {}{}  station {:.1}-{:.1} m  {}/{}  {:.1} m away",
        roi.id,
        roi.kind.name(),
        roi.lane.map_or(String::new(), |l| format!("  lane {l}")),
        roi.station_m[0],
        roi.station_m[1],
        view.camera,
        view.image,
        view.distance_m
    );
    draw_label(&mut image, &font, &title, Vec2::new(4.0, 4.0), WHITE);
    Ok(image)
}

/// "ROI 3 narrow_lane  station 203.6-283.0 m".
pub fn roi_caption(roi: &Roi) -> String {
    format!("ROI {} {}  station {:.1}-{:.1} m", roi.id, roi.kind.name(), roi.station_m[0], roi.station_m[1])
}

fn overlaps(a: &Rect, b: &Rect) -> bool {
    a.x < b.x + b.width as i32
        && b.x < a.x + a.width as i32
        && a.y < b.y + b.height as i32
        && b.y < a.y + a.height as i32
}

/// The 3D view of `roi`: `points` (relative to `origin`) coloured by intensity, seen from behind
/// the ROI's start, above; the ROI polygon in red and the centerline points over it.
pub fn render_roi_view(
    ctx: &GpuContext,
    renderer: &PointCloudRenderer,
    roi: &Roi,
    points: &NearPoints,
    origin: DVec3,
) -> Result<RgbaImage> {
    let local = |p: [f64; 3]| (DVec3::from_array(p) - origin).as_vec3();
    let start = (local(roi.start_pair[0]) + local(roi.start_pair[1])) * 0.5;
    let end = (local(roi.end_pair[0]) + local(roi.end_pair[1])) * 0.5;
    let along = (end - start).truncate();
    let dir = along.try_normalize().unwrap_or(glam::Vec2::X).extend(0.0);
    let length = along.length();
    let target = (start + end) * 0.5;
    let back = (0.5 * length + 12.0).max(15.0);
    let eye = target - dir * back + Vec3::Z * (0.5 * back).max(8.0);
    let [w, h] = VIEW_3D_SIZE_PX;
    let mut view = View::look_at(w, h, eye, target, Vec3::Z, 50f32.to_radians());
    view.point_size_px = 2.0;
    view.background = [20, 22, 28, 255];
    let (lo, hi) = points.intensity.as_deref().map_or((0.0, 1.0), intensity_range);
    let colors = match &points.intensity {
        Some(values) => PointColors::Scalar { values, map: ColorMap::Gray, min: lo, max: hi },
        None => PointColors::Uniform([200, 200, 200, 255]),
    };
    let scene = PointScene { positions: &points.positions_local, colors };
    let mut image = renderer.render(&ctx.device, &ctx.queue, &scene, &view).map_err(render_error)?;
    // Every few pairs a small dot (cyan measured, magenta interpolated), then the polygon on top.
    for (k, p) in roi.points().enumerate().filter(|(k, _)| (k / 2) % 5 == 0) {
        if let Some((px, _)) = view.project_px(local(p)) {
            let color = if roi.centerline[k / 2].measured { CYAN } else { MAGENTA };
            fill_rect(&mut image, Rect::new(px.x as i32 - 1, px.y as i32 - 1, 3, 3), color);
        }
    }
    let polygon = roi.polygon();
    let ring: Vec<Vec2> =
        polygon.iter().chain(polygon.first()).filter_map(|&p| view.project_px(local(p)).map(|(px, _)| px)).collect();
    draw_polyline(&mut image, &ring, 4.0, [0, 0, 0, 170]);
    draw_polyline(&mut image, &ring, 2.0, RED);
    let font = font()?;
    let title = format!(
        "{}  {} LiDAR points (intensity, grey), ROI polygon red",
        roi_caption(roi),
        points.positions_local.len()
    );
    draw_label(&mut image, &font, &title, Vec2::new(4.0, 4.0), WHITE);
    Ok(image)
}

/// Tiles (with captions) in a grid `columns` wide, each scaled to `tile_width_px`.
pub fn contact_sheet(tiles: &[(RgbaImage, String)], columns: usize, tile_width_px: u32) -> Result<RgbaImage> {
    let font = font()?;
    let scaled: Vec<RgbaImage> = tiles
        .iter()
        .map(|(img, caption)| {
            let scale = f64::from(tile_width_px) / f64::from(img.width.max(1));
            let h = ((f64::from(img.height) * scale).round() as u32).max(1);
            let src = image::RgbaImage::from_raw(img.width, img.height, img.rgba.clone())
                .ok_or_else(|| Error::InvalidInput("tile buffer size".into()))?;
            let resized = image::imageops::resize(&src, tile_width_px, h, image::imageops::FilterType::Triangle);
            let mut tile = RgbaImage::from_rgba(tile_width_px, h, resized.into_raw()).map_err(render_error)?;
            draw_label(&mut tile, &font, caption, Vec2::new(3.0, 3.0), WHITE);
            Ok(tile)
        })
        .collect::<Result<_>>()?;
    let columns = columns.max(1);
    let tile_h = scaled.iter().map(|t| t.height).max().unwrap_or(1);
    let rows = scaled.len().div_ceil(columns).max(1) as u32;
    let gap = 4;
    let width = columns as u32 * (tile_width_px + gap);
    let mut sheet = RgbaImage::new(width, rows * (tile_h + gap), [30, 30, 30, 255]);
    for (k, t) in scaled.iter().enumerate() {
        let (c, r) = ((k % columns) as u32, (k / columns) as u32);
        super::draw::paste(&mut sheet, t, c * (tile_width_px + gap), r * (tile_h + gap));
    }
    Ok(sheet)
}
