//! QC snapshots people look at: backprojected points marked in their images (closest image and a
//! strip of the following ones), intersection measurements against the solution's re-projection,
//! and a 3D view of the solution among the LiDAR points. Drawn with georay-render's overlays.

use std::path::{Path, PathBuf};

use georay_render::overlay::{
    draw_legend, draw_line, draw_marker, draw_polyline, draw_text, fill_rect, Font, Legend, Marker, Rect,
};
use georay_render::{ColorMap, PointCloudRenderer, PointColors, PointScene, RgbaImage, View};
use glam::{DVec2, DVec3, Vec2, Vec3};
use serde::Serialize;

use crate::fusion::backproject::BackprojectionResult;
use crate::fusion::image_catalog::ImageCatalog;
use crate::fusion::intersect::Intersection;
use crate::{Error, Result};

/// A backprojected point.
pub const MAGENTA: [u8; 4] = [255, 0, 255, 255];
/// A measured pixel.
pub const RED: [u8; 4] = [255, 0, 0, 255];
/// A true pixel (QC).
pub const GREEN: [u8; 4] = [0, 230, 0, 255];
/// A re-projected solution.
pub const CYAN: [u8; 4] = [0, 230, 255, 255];
/// Error vectors.
pub const YELLOW: [u8; 4] = [255, 230, 0, 255];
/// Label text.
pub const WHITE: [u8; 4] = [255, 255, 255, 255];
/// Half-size of the point markers, pixels.
pub const MARKER_RADIUS_PX: f32 = 9.0;
/// Label text height, pixels.
pub const TEXT_PX: f32 = 13.0;
/// Most images in a strip after the closest one.
pub const STRIP_IMAGES: usize = 6;
/// Strip tiles are scaled to at most this height, pixels (and at most 3/4 of the image).
pub const STRIP_TILE_HEIGHT_PX: u32 = 240;

/// Maps a renderer error into georay's.
pub fn render_error(e: georay_render::Error) -> Error {
    Error::Gpu(format!("render: {e}"))
}

/// The overlay font (DejaVu Sans, embedded).
pub fn font() -> Result<Font> {
    Font::dejavu_sans().map_err(render_error)
}

/// Decodes an image file, scaled by `scale` (1 = as is).
pub fn load_image(path: &Path, scale: f64) -> Result<RgbaImage> {
    let decoded = image::open(path).map_err(|e| Error::io(path, std::io::Error::other(e)))?;
    let mut rgba = decoded.to_rgba8();
    if scale != 1.0 {
        let w = ((f64::from(rgba.width()) * scale).round() as u32).max(1);
        let h = ((f64::from(rgba.height()) * scale).round() as u32).max(1);
        rgba = image::imageops::resize(&rgba, w, h, image::imageops::FilterType::Triangle);
    }
    let (w, h) = rgba.dimensions();
    RgbaImage::from_rgba(w, h, rgba.into_raw()).map_err(render_error)
}

/// Writes `image` as PNG, creating the folder.
pub fn save_png(path: &Path, image: &RgbaImage) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    }
    georay_render::write_png(path, image).map_err(render_error)
}

/// Overlay coordinates of an OpenCV pixel (whose (0, 0) is the centre of the top-left pixel).
pub fn overlay_px(pixel: DVec2) -> Vec2 {
    Vec2::new(pixel.x as f32 + 0.5, pixel.y as f32 + 0.5)
}

/// Text on a translucent dark box, kept inside the image; returns the box.
pub fn draw_label(image: &mut RgbaImage, font: &Font, text: &str, top_left: Vec2, color: [u8; 4]) -> Rect {
    let (w, h) = font.measure(text, TEXT_PX);
    let max_x = (image.width as f32 - w - 3.0).max(2.0);
    let max_y = (image.height as f32 - h - 3.0).max(2.0);
    let at = Vec2::new(top_left.x.clamp(2.0, max_x), top_left.y.clamp(2.0, max_y));
    let backdrop = Rect::new(at.x as i32 - 2, at.y as i32 - 2, w.ceil() as u32 + 4, h.ceil() as u32 + 4);
    fill_rect(image, backdrop, [0, 0, 0, 170]);
    draw_text(image, font, text, at, TEXT_PX, color);
    backdrop
}

/// A cross and a circle centred on `center` (overlay coordinates), 2 px lines on a dark outline
/// for contrast on any background.
pub fn draw_point_marker(image: &mut RgbaImage, center: Vec2, radius_px: f32, color: [u8; 4]) {
    let circle: Vec<Vec2> =
        (0..=48).map(|k| center + radius_px * Vec2::from_angle(k as f32 * std::f32::consts::TAU / 48.0)).collect();
    let arms = [
        (Vec2::new(-radius_px, 0.0), Vec2::new(radius_px, 0.0)),
        (Vec2::new(0.0, -radius_px), Vec2::new(0.0, radius_px)),
    ];
    for (width_px, c) in [(4.0, [0, 0, 0, 150]), (2.0, color)] {
        draw_polyline(image, &circle, width_px, c);
        for (a, b) in arms {
            draw_line(image, center + a, center + b, width_px, c);
        }
    }
}

/// A marker with a label beside it (right and above, flipped to stay inside the image); returns
/// the label's box.
pub fn mark_labelled(image: &mut RgbaImage, font: &Font, center: Vec2, color: [u8; 4], text: &str) -> Rect {
    draw_point_marker(image, center, MARKER_RADIUS_PX, color);
    let (w, h) = font.measure(text, TEXT_PX);
    let right = center.x + MARKER_RADIUS_PX + 4.0;
    let x = if right + w < image.width as f32 { right } else { center.x - MARKER_RADIUS_PX - 4.0 - w };
    let above = center.y - MARKER_RADIUS_PX - h - 2.0;
    let y = if above > 2.0 { above } else { center.y + MARKER_RADIUS_PX + 2.0 };
    draw_label(image, font, text, Vec2::new(x, y), color)
}

/// What [`write_backprojection_snapshots`] wrote.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BackprojectionSnapshots {
    /// The closest image with the point marked.
    pub closest_png: PathBuf,
    /// `camera/image` of the closest image.
    pub closest_image: String,
    /// The point's pixel in it (OpenCV convention).
    pub closest_pixel: DVec2,
    /// The strip of the following images of that camera (absent when no later image sees it).
    pub strip_png: Option<PathBuf>,
    /// `camera/image` of the strip's tiles, in time order (the closest first).
    pub strip_images: Vec<String>,
    /// Scale of the strip's tiles relative to the images.
    pub strip_scale: f64,
    /// `camera/image` of every other image that sees the point, nearest first.
    pub other_images: Vec<String>,
}

/// Writes `closest.png` (the nearest hit, marked and labelled) and `strip.png` (that image and
/// up to [`STRIP_IMAGES`] following images of the same camera that see the point, side by side,
/// scaled down) into `dir`. None when no image sees the point.
pub fn write_backprojection_snapshots(
    catalog: &ImageCatalog,
    result: &BackprojectionResult,
    dir: &Path,
) -> Result<Option<BackprojectionSnapshots>> {
    let Some(closest) = result.hits.first() else { return Ok(None) };
    let font = font()?;
    let path_of = |index: usize, name: &str| -> Result<PathBuf> {
        let camera = catalog
            .camera_of(index)
            .ok_or_else(|| Error::InvalidInput(format!("image index {index} is not in the catalogue")))?;
        Ok(camera.images_dir.join(name))
    };
    let id = |camera: &str, image: &str| format!("{camera}/{image}");
    let mut image = load_image(&path_of(closest.image_index, &closest.image)?, 1.0)?;
    let text = format!("{} - {:.1} m", id(&closest.camera, &closest.image), closest.distance_m);
    let _ = mark_labelled(&mut image, &font, overlay_px(closest.pixel), MAGENTA, &text);
    let closest_png = dir.join("closest.png");
    save_png(&closest_png, &image)?;

    let mut sequence: Vec<_> =
        result.hits.iter().filter(|h| h.camera == closest.camera && h.time_s >= closest.time_s).collect();
    sequence.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
    sequence.truncate(STRIP_IMAGES + 1);
    let scale = (f64::from(STRIP_TILE_HEIGHT_PX) / f64::from(image.height.max(1))).min(0.75);
    let mut tiles = Vec::new();
    for hit in &sequence {
        let mut tile = load_image(&path_of(hit.image_index, &hit.image)?, scale)?;
        let center = overlay_px(hit.pixel * scale);
        draw_point_marker(&mut tile, center, MARKER_RADIUS_PX * 0.75, MAGENTA);
        let caption = format!("{}  {:.1} m  t={:.2} s", hit.image, hit.distance_m, hit.time_s);
        draw_label(&mut tile, &font, &caption, Vec2::new(3.0, 3.0), WHITE);
        tiles.push(tile);
    }
    let strip_png = if sequence.len() > 1 {
        let path = dir.join("strip.png");
        save_png(&path, &side_by_side(&tiles, 4))?;
        Some(path)
    } else {
        None
    };
    Ok(Some(BackprojectionSnapshots {
        closest_png,
        closest_image: id(&closest.camera, &closest.image),
        closest_pixel: closest.pixel,
        strip_png,
        strip_images: sequence.iter().map(|h| id(&h.camera, &h.image)).collect(),
        strip_scale: scale,
        other_images: result.hits.iter().skip(1).map(|h| id(&h.camera, &h.image)).collect(),
    }))
}

/// Tiles left to right on a dark background, `gap_px` apart.
pub fn side_by_side(tiles: &[RgbaImage], gap_px: u32) -> RgbaImage {
    let width = tiles.iter().map(|t| t.width + gap_px).sum::<u32>().saturating_sub(gap_px).max(1);
    let height = tiles.iter().map(|t| t.height).max().unwrap_or(1);
    let mut out = RgbaImage::new(width, height, [30, 30, 30, 255]);
    let mut x0 = 0;
    for tile in tiles {
        for y in 0..tile.height {
            for x in 0..tile.width {
                if let Some(p) = tile.pixel(x, y) {
                    out.set_pixel(x0 + x, y, p);
                }
            }
        }
        x0 += tile.width + gap_px;
    }
    out
}

/// One intersection snapshot written.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RaySnapshot {
    /// `camera/image`.
    pub image: String,
    /// The PNG.
    pub png: PathBuf,
    /// Measured pixel (red).
    pub pixel_measured: DVec2,
    /// The solution re-projected (cyan), when it projects.
    pub pixel_reprojected: Option<DVec2>,
}

/// File name of a snapshot of `camera/image`: path separators and dots become `_`.
pub fn snapshot_name(camera: &str, image: &str) -> String {
    let stem = image.rsplit_once('.').map_or(image, |(s, _)| s);
    let clean: String = stem.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' { c } else { '_' }).collect();
    format!("{camera}_{clean}.png")
}

/// One PNG per measured image: the measurement in red, the solution re-projected in cyan, the
/// residual between them, labelled.
pub fn write_intersection_snapshots(
    catalog: &ImageCatalog,
    result: &Intersection,
    dir: &Path,
) -> Result<Vec<RaySnapshot>> {
    let font = font()?;
    let mut out = Vec::new();
    for ray in &result.rays {
        let index = catalog
            .find(&ray.camera, &ray.image)
            .ok_or_else(|| Error::InvalidInput(format!("{}/{} is not in the catalogue", ray.camera, ray.image)))?;
        let camera = catalog.camera_of(index).ok_or_else(|| Error::InvalidInput("image names no camera".into()))?;
        let mut image = load_image(&camera.images_dir.join(&ray.image), 1.0)?;
        let measured = overlay_px(ray.pixel_measured);
        if let Some(re) = ray.pixel_reprojected {
            draw_line(&mut image, measured, overlay_px(re), 1.5, YELLOW);
            draw_marker(&mut image, overlay_px(re), Marker::DiagonalCross, 2.0 * MARKER_RADIUS_PX, CYAN);
            draw_marker(&mut image, overlay_px(re), Marker::Circle, 1.4 * MARKER_RADIUS_PX, CYAN);
        }
        draw_point_marker(&mut image, measured, MARKER_RADIUS_PX, RED);
        let residual = ray.residual_px.map_or_else(|| "not re-projected".to_string(), |r| format!("{r:.2} px"));
        draw_label(
            &mut image,
            &font,
            &format!("{}/{}  residual {residual}", ray.camera, ray.image),
            Vec2::splat(3.0),
            WHITE,
        );
        // The key goes under the title, or at the bottom when the measurement is up there.
        let key_y =
            if measured.y > 3.0 * TEXT_PX + 30.0 { TEXT_PX + 10.0 } else { image.height as f32 - 2.0 * TEXT_PX - 10.0 };
        draw_label(&mut image, &font, "+ measured", Vec2::new(3.0, key_y), RED);
        draw_label(&mut image, &font, "x solution re-projected", Vec2::new(3.0, key_y + TEXT_PX + 5.0), CYAN);
        let png = dir.join(snapshot_name(&ray.camera, &ray.image));
        save_png(&png, &image)?;
        out.push(RaySnapshot {
            image: format!("{}/{}", ray.camera, ray.image),
            png,
            pixel_measured: ray.pixel_measured,
            pixel_reprojected: ray.pixel_reprojected,
        });
    }
    Ok(out)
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
