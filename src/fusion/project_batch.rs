//! Many world points through one camera in f64 on the CPU (rayon): per point its pixel, or NaN and
//! the reason it has none. The bulk form of `Camera::project` the Python `Camera.project` calls.

use glam::{DVec2, DVec3};
use rayon::prelude::*;

use crate::camera::Camera;
use crate::geometry::Pose;
use crate::{Error, Result};

/// Points per rayon task: large enough that scheduling costs nothing next to the projection.
const POINTS_PER_TASK: usize = 4096;

/// Projects `points_in_world` through `camera_from_world` and `camera` (the f64
/// [`Camera::project`], the same pixel as `cv2.projectPoints` for a pinhole). Writes per point the
/// pixel (`NaN, NaN` when rejected) into `pixels_px` and the reject code (0 = projected, else
/// [`crate::camera::RejectReason::code`]) into `reject_codes`. The output slices must have one
/// entry per point. Deterministic whatever the thread count (each point is independent).
pub fn project_points_f64(
    camera: &Camera,
    camera_from_world: &Pose,
    points_in_world: &[DVec3],
    pixels_px: &mut [DVec2],
    reject_codes: &mut [u32],
) -> Result<()> {
    if pixels_px.len() != points_in_world.len() || reject_codes.len() != points_in_world.len() {
        return Err(Error::InvalidInput(format!(
            "{} points need as many pixels and reject codes, got {} and {}",
            points_in_world.len(),
            pixels_px.len(),
            reject_codes.len()
        )));
    }
    points_in_world
        .par_chunks(POINTS_PER_TASK)
        .zip(pixels_px.par_chunks_mut(POINTS_PER_TASK))
        .zip(reject_codes.par_chunks_mut(POINTS_PER_TASK))
        .for_each(|((points, pixels), codes)| {
            for ((p, pixel), code) in points.iter().zip(pixels).zip(codes) {
                (*pixel, *code) = match camera.project(camera_from_world.transform_point(*p)) {
                    Ok(image_point) => (image_point.pixel, 0),
                    Err(reason) => (DVec2::NAN, reason.code()),
                };
            }
        });
    Ok(())
}
