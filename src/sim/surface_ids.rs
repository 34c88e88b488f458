//! Per-pixel surface-id images (which scene object each camera pixel shows): exact visibility truth.

use std::path::Path;

use rayon::prelude::*;

use super::camera_render::PixelRays;
use super::primitives::Ray;
use super::scene::Scene;
use crate::geometry::Pose;
use crate::io::write_atomically;
use crate::{Error, Result};

/// Surface id of a pixel that shows no surface (sky, beyond range, or no ray through the lens).
pub const SKY_SURFACE_ID: u16 = u16::MAX;

/// The surface-id image of `scene` seen through `rays` at `world_from_camera`: per pixel centre the
/// object id of the nearest surface (0 = ground, as the truth LAZ's `object_id`), or
/// [`SKY_SURFACE_ID`]. The same rays as `render_image`, so each id matches its colour pixel.
pub fn render_surface_ids(
    scene: &Scene,
    rays: &PixelRays,
    world_from_camera: &Pose,
    max_range_m: f64,
) -> Result<image::ImageBuffer<image::Luma<u16>, Vec<u16>>> {
    let w = rays.width_px as usize;
    let mut ids = vec![SKY_SURFACE_ID; w * rays.height_px as usize];
    let too_large = std::sync::atomic::AtomicBool::new(false);
    ids.par_chunks_mut(w).enumerate().for_each(|(row, out)| {
        for (col, id) in out.iter_mut().enumerate() {
            let Some(d) = rays.ray(row * w + col) else { continue };
            let ray = Ray {
                origin: world_from_camera.translation,
                direction: world_from_camera.transform_vector(d).normalize(),
            };
            if let Some(hit) = scene.cast(&ray, 1e-6, max_range_m) {
                match u16::try_from(hit.object_id) {
                    Ok(v) if v != SKY_SURFACE_ID => *id = v,
                    _ => too_large.store(true, std::sync::atomic::Ordering::Relaxed),
                }
            }
        }
    });
    if too_large.into_inner() {
        return Err(Error::InvalidInput(format!(
            "a scene object id does not fit a 16-bit surface id (< {SKY_SURFACE_ID})"
        )));
    }
    let (width, height) = (rays.width_px, rays.height_px);
    image::ImageBuffer::from_raw(width, height, ids)
        .ok_or_else(|| Error::InvalidInput(format!("surface-id image {width}x{height} px")))
}

/// Write `ids` as a 16-bit grayscale PNG at `path`, atomically.
pub fn write_surface_ids(path: &Path, ids: &image::ImageBuffer<image::Luma<u16>, Vec<u16>>) -> Result<()> {
    write_atomically(path, |f| {
        ids.write_to(f, image::ImageFormat::Png).map_err(|e| Error::io(path, std::io::Error::other(e)))
    })
}
