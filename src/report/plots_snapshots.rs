//! Plot snapshots: an image of a dataset with the plot boundary projected through the full camera
//! model (blue, clipped at the border and behind the camera) and the selected point marked; crops
//! of it for the growth grid.

use std::path::Path;

use georay_render::overlay::draw_polyline;
use georay_render::RgbaImage;
use glam::{DVec2, DVec3, Vec2};
use serde::Serialize;

use super::draw::{draw_label, draw_point_marker, load_image, overlay_px, MAGENTA, MARKER_RADIUS_PX, WHITE};
use crate::apps::plots::image_polygon::{project_polygon, ImagePolygon};
use crate::fusion::backproject::ImageHit;
use crate::fusion::image_catalog::ImageCatalog;
use crate::{Error, Result};

/// The plot boundary's colour.
pub const BLUE: [u8; 4] = [30, 110, 255, 255];
/// Width of the boundary line, pixels.
pub const BOUNDARY_WIDTH_PX: f32 = 2.5;

/// One image of a plot.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlotImage {
    /// `camera/image`.
    pub image: String,
    pub time_s: f64,
    /// Distance from the camera centre to the selected point, metres.
    pub distance_m: f64,
    /// The selected point's pixel.
    pub point_px: DVec2,
    /// The plot's boundary in the image.
    pub polygon: ImagePolygon,
}

/// Draws an [`ImagePolygon`] (pieces scaled by `scale`, shifted by `offset_px`).
pub fn draw_image_polygon(image: &mut RgbaImage, polygon: &ImagePolygon, scale: f64, offset_px: Vec2) {
    for piece in &polygon.pieces {
        let points: Vec<Vec2> = piece.iter().map(|p| overlay_px(*p * scale) + offset_px).collect();
        draw_polyline(image, &points, BOUNDARY_WIDTH_PX + 2.0, [0, 0, 0, 140]);
        draw_polyline(image, &points, BOUNDARY_WIDTH_PX, BLUE);
    }
}

/// Loads the image of `hit`, projects `ring_in_world` into it and draws the boundary and the
/// point (no caption: [`caption`] adds one after any crop).
pub fn plot_image(catalog: &ImageCatalog, hit: &ImageHit, ring_in_world: &[DVec3]) -> Result<(RgbaImage, PlotImage)> {
    let camera = catalog
        .camera_of(hit.image_index)
        .ok_or_else(|| Error::InvalidInput(format!("image index {} is not in the catalogue", hit.image_index)))?;
    let posed = &catalog.images[hit.image_index];
    let polygon = project_polygon(&camera.camera, &posed.camera_from_world, ring_in_world);
    let mut image = load_image(&camera.images_dir.join(&hit.image), 1.0)?;
    draw_image_polygon(&mut image, &polygon, 1.0, Vec2::ZERO);
    draw_point_marker(&mut image, overlay_px(hit.pixel), MARKER_RADIUS_PX, MAGENTA);
    let info = PlotImage {
        image: format!("{}/{}", hit.camera, hit.image),
        time_s: hit.time_s,
        distance_m: hit.distance_m,
        point_px: hit.pixel,
        polygon,
    };
    Ok((image, info))
}

/// The part of `image` around the plot (the boundary's pixels and the point, with a margin of
/// half their extent, at least 40 px), scaled to fit `size_px`.
pub fn plot_crop(image: &RgbaImage, info: &PlotImage, size_px: [u32; 2]) -> RgbaImage {
    let mut lo = info.point_px;
    let mut hi = info.point_px;
    for p in info.polygon.pieces.iter().flatten() {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let margin = ((hi - lo) * 0.5).max(DVec2::splat(40.0));
    let (w, h) = (f64::from(image.width), f64::from(image.height));
    let x0 = (lo.x - margin.x).clamp(0.0, w - 1.0) as u32;
    let y0 = (lo.y - margin.y).clamp(0.0, h - 1.0) as u32;
    let x1 = ((hi.x + margin.x).clamp(0.0, w - 1.0) as u32).max(x0 + 1);
    let y1 = ((hi.y + margin.y).clamp(0.0, h - 1.0) as u32).max(y0 + 1);
    let mut crop = image::RgbaImage::new(x1 - x0, y1 - y0);
    for (x, y, px) in crop.enumerate_pixels_mut() {
        *px = image::Rgba(image.pixel(x0 + x, y0 + y).unwrap_or([0, 0, 0, 255]));
    }
    let scale = (f64::from(size_px[0]) / f64::from(crop.width())).min(f64::from(size_px[1]) / f64::from(crop.height()));
    let (cw, ch) = (
        ((f64::from(crop.width()) * scale).round() as u32).clamp(1, size_px[0]),
        ((f64::from(crop.height()) * scale).round() as u32).clamp(1, size_px[1]),
    );
    let resized = image::imageops::resize(&crop, cw, ch, image::imageops::FilterType::Triangle);
    let mut out = RgbaImage::new(size_px[0], size_px[1], [30, 30, 30, 255]);
    let (ox, oy) = ((size_px[0] - cw) / 2, (size_px[1] - ch) / 2);
    for (x, y, px) in resized.enumerate_pixels() {
        out.set_pixel(ox + x, oy + y, px.0);
    }
    out
}

/// Draws `title` at the top left.
pub fn caption(image: &mut RgbaImage, title: &str) -> Result<()> {
    draw_label(image, &super::draw::font()?, title, Vec2::splat(3.0), WHITE);
    Ok(())
}

/// Writes `image` as PNG `path`.
pub fn save_plot_png(path: &Path, image: &RgbaImage) -> Result<()> {
    super::draw::save_png(path, image)
}
