//! Camera images by ray casting the scene through the full camera model (distortion included).

use glam::{DVec2, DVec3};
use rayon::prelude::*;

use super::primitives::Ray;
use super::scene::Scene;
use crate::camera::Camera;
use crate::geometry::Pose;

/// The unit ray of every pixel centre in the camera frame, row-major; None where the lens model
/// has no ray (extreme fisheye corners). The iterative undistortion runs once per camera, not per
/// image.
pub struct PixelRays {
    pub width_px: u32,
    pub height_px: u32,
    rays: Vec<Option<DVec3>>,
}

impl PixelRays {
    /// Undistort every pixel centre of `camera`.
    pub fn new(camera: &Camera) -> Self {
        let (w, h) = (camera.width_px, camera.height_px);
        let rays = (0..w as usize * h as usize)
            .into_par_iter()
            .map(|i| {
                let pixel = DVec2::new((i % w as usize) as f64, (i / w as usize) as f64);
                // A pixel without a ray (outside the model's domain) stays black in every image.
                camera.pixel_to_ray(pixel).ok()
            })
            .collect();
        Self { width_px: w, height_px: h, rays }
    }

    /// The unit ray of row-major pixel `index`, camera frame (None: no ray or out of range).
    pub fn ray(&self, index: usize) -> Option<glam::DVec3> {
        self.rays.get(index).copied().flatten()
    }
}

/// Render an RGB8 image of `scene` seen through `rays` at `world_from_camera`: one ray per pixel
/// centre; pixels without a ray stay black.
pub fn render_image(scene: &Scene, rays: &PixelRays, world_from_camera: &Pose, max_range_m: f64) -> image::RgbImage {
    let w = rays.width_px as usize;
    let mut pixels = vec![0u8; w * rays.height_px as usize * 3];
    pixels.par_chunks_mut(w * 3).zip(rays.rays.par_chunks(w)).for_each(|(out, row)| {
        for (col, ray_in_camera) in row.iter().enumerate() {
            if let Some(d) = ray_in_camera {
                let ray = Ray {
                    origin: world_from_camera.translation,
                    direction: world_from_camera.transform_vector(*d).normalize(),
                };
                out[col * 3..col * 3 + 3].copy_from_slice(&scene.color_along(&ray, max_range_m));
            }
        }
    });
    image::RgbImage::from_raw(rays.width_px, rays.height_px, pixels)
        .unwrap_or_else(|| image::RgbImage::new(rays.width_px, rays.height_px))
}
