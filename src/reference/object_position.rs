//! f64 oracle of the object-position rule: every point projected with `Camera::project` in f64, the
//! box region, median depth, tolerance, coordinate-wise median; written without the library's
//! association code (its own selection, sort and median).

use glam::DVec3;

use crate::camera::Camera;
use crate::geometry::Pose;

/// The rule's result: the visible-surface median in the camera frame and the points it kept.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferencePosition {
    pub position_in_camera: DVec3,
    pub depth_m: f64,
    pub points_in_region: usize,
    pub points_kept: usize,
}

fn middle(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

/// Points of `points_in_world` whose f64 projection falls in the box region `fractions`
/// (`[x0, x1, y0, y1]` of the box `[x1, y1, x2, y2]`, pixel-edge coordinates), median depth d,
/// points within `max(tau_min_m, tau_relative * d)` kept, their coordinate-wise median. None when
/// fewer than `min_points` are kept.
#[allow(clippy::too_many_arguments)]
pub fn object_position_f64(
    camera: &Camera,
    camera_from_world: &Pose,
    points_in_world: &[DVec3],
    box_px: [f64; 4],
    fractions: [f64; 4],
    tau_min_m: f64,
    tau_relative: f64,
    min_points: usize,
) -> Option<ReferencePosition> {
    let w = box_px[2] - box_px[0];
    let h = box_px[3] - box_px[1];
    // Pixel centres are at integer coordinates: an edge coordinate e is the pixel coordinate e - 0.5.
    let (u_lo, u_hi) = (box_px[0] + fractions[0] * w - 0.5, box_px[0] + fractions[1] * w - 0.5);
    let (v_lo, v_hi) = (box_px[1] + fractions[2] * h - 0.5, box_px[1] + fractions[3] * h - 0.5);
    let mut region = Vec::new();
    for p in points_in_world {
        let c = camera_from_world.rotation * *p + camera_from_world.translation;
        if let Ok(ip) = camera.project(c) {
            if ip.pixel.x >= u_lo && ip.pixel.x < u_hi && ip.pixel.y >= v_lo && ip.pixel.y < v_hi {
                region.push((c, ip.depth_m));
            }
        }
    }
    if region.is_empty() {
        return None;
    }
    let depth_m = middle(region.iter().map(|r| r.1).collect());
    let tau = tau_min_m.max(tau_relative * depth_m);
    let kept: Vec<DVec3> = region.iter().filter(|r| (r.1 - depth_m).abs() <= tau).map(|r| r.0).collect();
    if kept.len() < min_points.max(1) {
        return None;
    }
    let position_in_camera = DVec3::new(
        middle(kept.iter().map(|p| p.x).collect()),
        middle(kept.iter().map(|p| p.y).collect()),
        middle(kept.iter().map(|p| p.z).collect()),
    );
    Some(ReferencePosition { position_in_camera, depth_m, points_in_region: region.len(), points_kept: kept.len() })
}
