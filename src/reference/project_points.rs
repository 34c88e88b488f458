//! f64 oracle for project_points: world point -> camera frame -> `Camera::project`, no f32 anywhere.

use glam::DVec3;

use crate::camera::{Camera, ImagePoint, RejectReason};
use crate::geometry::Pose;

/// Project each mapping-frame point in f64 with the camera model's own (OpenCV-checked) projection.
pub fn project_points(
    camera: &Camera,
    camera_from_world: &Pose,
    points_in_world: &[DVec3],
) -> Vec<Result<ImagePoint, RejectReason>> {
    points_in_world
        .iter()
        .map(|p| {
            if !p.is_finite() {
                return Err(RejectReason::NonFinite);
            }
            camera.project(camera_from_world.transform_point(*p))
        })
        .collect()
}
