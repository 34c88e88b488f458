//! From a project file to the sensor model: cameras, mountings, trajectory, image poses.

use crate::camera::{BrownConrady, Camera, Intrinsics, KannalaBrandt};
use crate::geometry::Pose;
use crate::project::{CameraModelKind, CameraModelSpec, CameraSpec, Project};
use crate::trajectory::{read_trajectory, Trajectory};
use crate::{Error, Result};

/// The camera model of a project-file spec; wrong distortion lengths are errors naming the camera.
pub fn camera_from_spec(name: &str, spec: &CameraModelSpec) -> Result<Camera> {
    let intrinsics = Intrinsics { fx: spec.fx, fy: spec.fy, cx: spec.cx, cy: spec.cy };
    match spec.model {
        // An empty distortion list (allowed by the project file) means no distortion.
        CameraModelKind::Pinhole if spec.distortion.is_empty() => {
            Ok(Camera::pinhole(spec.width, spec.height, intrinsics, BrownConrady::default()))
        }
        CameraModelKind::Pinhole => {
            let d = BrownConrady::from_opencv(&spec.distortion)
                .map_err(|e| Error::InvalidInput(format!("camera {name}: {e}")))?;
            Ok(Camera::pinhole(spec.width, spec.height, intrinsics, d))
        }
        CameraModelKind::Fisheye => match spec.distortion.as_slice() {
            [] => Ok(Camera::fisheye(spec.width, spec.height, intrinsics, KannalaBrandt::default())),
            &[k1, k2, k3, k4] => {
                Ok(Camera::fisheye(spec.width, spec.height, intrinsics, KannalaBrandt { k1, k2, k3, k4 }))
            }
            other => Err(Error::InvalidInput(format!(
                "camera {name}: fisheye needs 4 coefficients k1..k4, got {}",
                other.len()
            ))),
        },
        CameraModelKind::Equirectangular => Ok(Camera::equirectangular(spec.width, spec.height)),
    }
}

/// The project's trajectory, read once.
pub fn project_trajectory(project: &Project) -> Result<Trajectory> {
    read_trajectory(&project.trajectory.path, project.trajectory.format, &project.trajectory.read_options())
}

/// `camera_from_world` of one image: the camera's clock offset applied, then
/// `camera_from_body * body_from_world(t)`.
pub fn image_camera_from_world(trajectory: &Trajectory, camera: &CameraSpec, image_time_s: f64) -> Result<Pose> {
    super::projection::camera_from_world_at(
        trajectory,
        &camera.mounting.mounting(),
        image_time_s,
        camera.clock_offset_s,
    )
}
