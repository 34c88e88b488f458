//! Camera images by ray casting the scene through the full camera model (distortion included).

use glam::DVec2;
use rayon::prelude::*;

use super::materials::SKY_RGB;
use super::primitives::Ray;
use super::scene::Scene;
use crate::camera::Camera;
use crate::geometry::Pose;

/// Render an RGB8 image (row-major, 3 bytes per pixel) of `scene` seen by `camera` at
/// `world_from_camera`: one ray per pixel centre, through `Camera::pixel_to_ray`.
pub fn render_image(scene: &Scene, camera: &Camera, world_from_camera: &Pose, max_range_m: f64) -> image::RgbImage {
    let (w, h) = (camera.width_px, camera.height_px);
    let mut pixels = vec![0u8; w as usize * h as usize * 3];
    pixels.par_chunks_mut(w as usize * 3).enumerate().for_each(|(row, out)| {
        for col in 0..w as usize {
            let rgb = match camera.pixel_to_ray(DVec2::new(col as f64, row as f64)) {
                Ok(ray_in_camera) => {
                    let ray = Ray {
                        origin: world_from_camera.translation,
                        direction: world_from_camera.transform_vector(ray_in_camera).normalize(),
                    };
                    scene.color_along(&ray, max_range_m)
                }
                // Pixels outside the lens model's domain (extreme fisheye corners) stay black.
                Err(_) => [0, 0, 0],
            };
            out[col * 3..col * 3 + 3].copy_from_slice(&rgb);
        }
    });
    image::RgbImage::from_raw(w, h, pixels).unwrap_or_else(|| image::RgbImage::from_pixel(w, h, image::Rgb(SKY_RGB)))
}
