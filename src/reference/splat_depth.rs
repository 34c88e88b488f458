//! f64 / serial oracles for splat_depth: a plain loop with `min`, no atomics, no f32 projection.
//! The sloped splat's written depth `(d * g[|dx|]) * g[|dy|]` is f32 by definition (the map holds
//! f32 bits), so [`splat_projected`] computes it the same way; [`depth_map_f64`] uses the exact
//! `d (1 + g |dx|) (1 + g |dy|)` in f64.

use glam::DVec3;

use crate::camera::Camera;
use crate::geometry::Pose;
use crate::kernels::project_points::ProjectedPoint;
use crate::kernels::splat_depth::{SplatParams, EMPTY_DEPTH_BITS};

/// Serial splat of already-projected points: for each point, for each pixel of its square, keep the
/// smaller depth. Same inputs as the kernel, so the result must equal it bit for bit.
pub fn splat_projected(params: &SplatParams, projected: &[ProjectedPoint]) -> Vec<u32> {
    let (w, h) = (i64::from(params.width_px), i64::from(params.height_px));
    let r = i64::from(params.splat_radius_px);
    let mut bits = vec![EMPTY_DEPTH_BITS; (w * h) as usize];
    for p in projected {
        let depth = f64::from(p.depth_m);
        if p.code != 0 || !(depth > 0.0 && p.depth_m.is_finite()) {
            continue;
        }
        let (cu, cv) = ((f64::from(p.u_px) + 0.5).floor() as i64, (f64::from(p.v_px) + 0.5).floor() as i64);
        for y in (cv - r).max(0)..=(cv + r).min(h - 1) {
            for x in (cu - r).max(0)..=(cu + r).min(w - 1) {
                let g = |k: i64| params.growth.as_flattened().get(k.unsigned_abs() as usize).copied().unwrap_or(1.0);
                let written = (p.depth_m * g(x - cu)) * g(y - cv);
                let cell = &mut bits[(y * w + x) as usize];
                if *cell == EMPTY_DEPTH_BITS || f64::from(written) < f64::from(f32::from_bits(*cell)) {
                    *cell = written.to_bits();
                }
            }
        }
    }
    bits
}

/// The whole chain in f64: `Camera::project` of each world point, then the same square splat with
/// `min`. Row-major depths, `f64::INFINITY` where no point landed.
pub fn depth_map_f64(camera: &Camera, camera_from_world: &Pose, points_in_world: &[DVec3], radius_px: u32) -> Vec<f64> {
    sloped_depth_map_f64(camera, camera_from_world, points_in_world, radius_px, 0.0)
}

/// [`depth_map_f64`] with the sloped splat: at offset (dx, dy) a point writes
/// `depth (1 + g |dx|) (1 + g |dy|)`, g = `depth_growth_per_px`.
pub fn sloped_depth_map_f64(
    camera: &Camera,
    camera_from_world: &Pose,
    points_in_world: &[DVec3],
    radius_px: u32,
    depth_growth_per_px: f64,
) -> Vec<f64> {
    let (w, h) = (i64::from(camera.width_px), i64::from(camera.height_px));
    let r = i64::from(radius_px);
    let mut depth = vec![f64::INFINITY; (w * h) as usize];
    for p in points_in_world {
        let Ok(ip) = camera.project(camera_from_world.transform_point(*p)) else { continue };
        if ip.depth_m.is_nan() || ip.depth_m <= 0.0 {
            continue;
        }
        let (cu, cv) = ((ip.pixel.x + 0.5).floor() as i64, (ip.pixel.y + 0.5).floor() as i64);
        for y in (cv - r).max(0)..=(cv + r).min(h - 1) {
            for x in (cu - r).max(0)..=(cu + r).min(w - 1) {
                let grow = |k: i64| 1.0 + depth_growth_per_px * k.unsigned_abs() as f64;
                let cell = &mut depth[(y * w + x) as usize];
                *cell = cell.min(ip.depth_m * grow(x - cu) * grow(y - cv));
            }
        }
    }
    depth
}
