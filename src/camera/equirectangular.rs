//! The 360-degree equirectangular panorama (Ladybug-style): longitude across, latitude down.

use glam::{DVec2, DVec3};
use std::f64::consts::{PI, TAU};

/// Pixel of a direction in the camera frame (x right, y down, z forward):
/// `lon = atan2(x, z)`, `lat = atan2(-y, hypot(x, z))`, `u = (lon / 2pi + 0.5) w - 0.5`,
/// `v = (0.5 - lat / pi) h - 0.5`. `u >= w - 0.5` (lon = +pi, straight behind) wraps to `u - w`, so
/// straight behind is `u = -0.5` whatever the sign of x's zero. Keep in sync with the WGSL kernel.
pub fn pixel_of_direction(direction: DVec3, width_px: u32, height_px: u32) -> DVec2 {
    let (w, h) = (f64::from(width_px), f64::from(height_px));
    let lon = direction.x.atan2(direction.z);
    let lat = (-direction.y).atan2(direction.x.hypot(direction.z));
    let mut u = (lon / TAU + 0.5) * w - 0.5;
    if u >= w - 0.5 {
        u -= w;
    }
    DVec2::new(u, (0.5 - lat / PI) * h - 0.5)
}

/// Unit ray of a pixel: the exact inverse of [`pixel_of_direction`].
pub fn ray_of_pixel(pixel: DVec2, width_px: u32, height_px: u32) -> DVec3 {
    let (w, h) = (f64::from(width_px), f64::from(height_px));
    let lon = ((pixel.x + 0.5) / w - 0.5) * TAU;
    let lat = (0.5 - (pixel.y + 0.5) / h) * PI;
    let (sin_lon, cos_lon) = lon.sin_cos();
    let (sin_lat, cos_lat) = lat.sin_cos();
    DVec3::new(cos_lat * sin_lon, -sin_lat, cos_lat * cos_lon)
}
