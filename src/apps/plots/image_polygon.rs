//! A ground polygon in an image through the full camera model: each edge sampled and projected
//! (distortion bends straight edges), cut where it leaves the image or passes behind the camera,
//! the cut found by bisection on the edge so pieces end on the border.

use glam::{DVec2, DVec3};
use serde::Serialize;

use crate::camera::Camera;
use crate::geometry::Pose;

/// Samples per polygon edge.
pub const SAMPLES_PER_EDGE: usize = 64;
/// Bisection steps for a cut (2^-30 of an edge).
const BISECTION_STEPS: usize = 30;

/// A polygon as the image shows it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ImagePolygon {
    /// Visible runs of the boundary, pixels (OpenCV convention); a fully visible boundary is one
    /// closed run (last point = first).
    pub pieces: Vec<Vec<DVec2>>,
    /// Each vertex's pixel, None where it does not project into the image.
    pub corners_px: Vec<Option<DVec2>>,
}

impl ImagePolygon {
    /// Whether any part of the boundary is in the image.
    pub fn is_visible(&self) -> bool {
        self.pieces.iter().any(|p| p.len() >= 2)
    }
}

/// Bisection between a visible parameter `visible_t` and a hidden one `hidden_t`: the visible end
/// of the final interval (so its pixel exists).
fn border_t(visible_t: f64, hidden_t: f64, visible: impl Fn(f64) -> bool) -> f64 {
    let (mut inside, mut outside) = (visible_t, hidden_t);
    for _ in 0..BISECTION_STEPS {
        let mid = 0.5 * (inside + outside);
        if visible(mid) {
            inside = mid;
        } else {
            outside = mid;
        }
    }
    inside
}

/// Projects the closed ring `ring_in_world` (mapping frame) into the image of `camera` at
/// `camera_from_world`.
pub fn project_polygon(camera: &Camera, camera_from_world: &Pose, ring_in_world: &[DVec3]) -> ImagePolygon {
    let pixel = |p: DVec3| camera.project(camera_from_world.transform_point(p)).ok().map(|s| s.pixel);
    let n = ring_in_world.len();
    let corners_px = ring_in_world.iter().map(|p| pixel(*p)).collect();
    let mut pieces: Vec<Vec<DVec2>> = Vec::new();
    let mut current: Vec<DVec2> = Vec::new();
    let mut all_visible = n > 0;
    for i in 0..n {
        let (a, b) = (ring_in_world[i], ring_in_world[(i + 1) % n]);
        let at = |t: f64| a + (b - a) * t;
        let mut prev_t = 0.0;
        let mut prev = pixel(a);
        if i == 0 {
            if let Some(px) = prev {
                current.push(px);
            }
        }
        for k in 1..=SAMPLES_PER_EDGE {
            let t = k as f64 / SAMPLES_PER_EDGE as f64;
            let here = pixel(at(t));
            match (prev, here) {
                (Some(_), Some(px)) => current.push(px),
                (Some(_), None) => {
                    // Leaving the image: the last visible point on the edge.
                    let lo = border_t(prev_t, t, |u| pixel(at(u)).is_some());
                    current.extend(pixel(at(lo)));
                    pieces.push(std::mem::take(&mut current));
                    all_visible = false;
                }
                (None, Some(px)) => {
                    // Entering: the first visible point.
                    let hi = border_t(t, prev_t, |u| pixel(at(u)).is_some());
                    current.extend(pixel(at(hi)));
                    current.push(px);
                    all_visible = false;
                }
                (None, None) => all_visible = false,
            }
            prev = here;
            prev_t = t;
        }
    }
    if !current.is_empty() {
        // The run through the first vertex continues the last one.
        match pieces.first_mut() {
            Some(first) if !all_visible && pixel(ring_in_world[0]).is_some() => {
                current.extend(first.iter().skip(1));
                *first = current;
            }
            _ => pieces.push(current),
        }
    }
    pieces.retain(|p| p.len() >= 2);
    ImagePolygon { pieces, corners_px }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::{BrownConrady, Intrinsics};
    use glam::{DMat3, DQuat};

    #[test]
    fn a_ground_polygon_around_the_camera_is_cut_on_the_image_border() {
        let intrinsics = Intrinsics { fx: 200.0, fy: 200.0, cx: 159.5, cy: 99.5 };
        let distortion = BrownConrady { k1: -0.1, k2: 0.02, ..BrownConrady::default() };
        let camera = Camera::pinhole(320, 200, intrinsics, distortion);
        // Looking along world +x from 2 m up: camera z = world x, camera x = -world y, camera y = -world z.
        let camera_from_world_rotation = DMat3::from_cols(DVec3::Z, -DVec3::X, -DVec3::Y);
        let rotation = DQuat::from_mat3(&camera_from_world_rotation);
        let centre = DVec3::new(0.0, 0.0, 2.0);
        let camera_from_world = Pose::new(rotation, -(rotation * centre));
        // Half of it lies behind the camera, the far part beyond the image's sides.
        let ring = [
            DVec3::new(-5.0, -20.0, 0.0),
            DVec3::new(20.0, -20.0, 0.0),
            DVec3::new(20.0, 20.0, 0.0),
            DVec3::new(-5.0, 20.0, 0.0),
        ];
        // A strip from behind the camera to far ahead: its long edges come from behind the camera.
        let strip = [
            DVec3::new(-5.0, -1.0, 0.0),
            DVec3::new(20.0, -1.0, 0.0),
            DVec3::new(20.0, 1.0, 0.0),
            DVec3::new(-5.0, 1.0, 0.0),
        ];
        let strip_polygon = project_polygon(&camera, &camera_from_world, &strip);
        assert_eq!(strip_polygon.pieces.len(), 1, "one run: up the right edge, across the far end, down the left");
        assert_eq!(strip_polygon.corners_px.iter().filter(|c| c.is_some()).count(), 2, "the far corners");
        let polygon = project_polygon(&camera, &camera_from_world, &ring);
        assert!(polygon.is_visible(), "{polygon:?}");
        assert_eq!(polygon.corners_px.iter().filter(|c| c.is_some()).count(), 0, "no corner is in view");
        let on_border = |p: DVec2| [p.x + 0.5, p.y + 0.5, 319.5 - p.x, 199.5 - p.y].iter().any(|d| d.abs() < 0.01);
        for piece in polygon.pieces.iter().chain(&strip_polygon.pieces) {
            assert!(piece.iter().all(|p| camera.contains_pixel(*p)), "{piece:?}");
            let (first, last) = (piece[0], piece[piece.len() - 1]);
            assert!(on_border(first) && on_border(last), "open runs end on the border: {first} {last}");
        }
    }
}
