//! QC snapshots people look at: a backprojected point marked in its images (the closest image and
//! a strip of the following ones) and intersection measurements against the solution's
//! re-projection. Drawn with georay-render's overlays.

use std::path::{Path, PathBuf};

use georay_render::overlay::{draw_line, draw_marker, Marker};
use glam::{DVec2, Vec2};
use serde::Serialize;

use super::draw::{
    draw_label, draw_point_marker, font, load_image, mark_labelled, overlay_px, save_png, side_by_side, CYAN, MAGENTA,
    MARKER_RADIUS_PX, RED, TEXT_PX, WHITE, YELLOW,
};
use crate::fusion::backproject::BackprojectionResult;
use crate::fusion::image_catalog::ImageCatalog;
use crate::fusion::intersect::Intersection;
use crate::{Error, Result};

/// Most images in a strip after the closest one.
pub const STRIP_IMAGES: usize = 6;
/// Strip tiles are scaled to at most this height, pixels (and at most 3/4 of the image).
pub const STRIP_TILE_HEIGHT_PX: u32 = 240;

/// Reads `image_path`, marks `pixel` (magenta cross and circle) and writes the PNG `out_path`.
pub fn write_marked_snapshot(image_path: &Path, pixel: DVec2, out_path: &Path) -> Result<()> {
    let mut image = load_image(image_path, 1.0)?;
    draw_point_marker(&mut image, overlay_px(pixel), MARKER_RADIUS_PX, MAGENTA);
    save_png(out_path, &image)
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
    mark_labelled(&mut image, &font, overlay_px(closest.pixel), MAGENTA, &text);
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
