//! World points into one image through the full chain, on the GPU kernel or its CPU twin.

use glam::DVec3;

use crate::camera::{Camera, CameraModel};
use crate::cpu;
use crate::geometry::{LocalOrigin, Mounting, Pose};
use crate::gpu::GpuContext;
use crate::kernels::project_points::{
    ProjectParams, ProjectPointsPipeline, ProjectedPoint, MODEL_EQUIRECTANGULAR, MODEL_FISHEYE, MODEL_PINHOLE,
};
use crate::trajectory::Trajectory;
use crate::{Error, Result};

/// `camera_from_world` at an image's timestamp: `camera_from_body * body_from_world(t)`, with the
/// camera's clock offset added to its own time to reach the trajectory's time base.
pub fn camera_from_world_at(
    trajectory: &Trajectory,
    camera_mounting: &Mounting,
    image_time_s: f64,
    clock_offset_s: f64,
) -> Result<Pose> {
    let world_from_body = trajectory.world_from_body_at(image_time_s + clock_offset_s)?;
    Ok((world_from_body * camera_mounting.body_from_sensor()).inverse())
}

/// Kernel parameters for `camera` seen from `camera_from_world`, relative to `origin`. The
/// composition `camera_from_world * world_from_local` happens in f64; only its result is rounded.
pub fn project_params(camera: &Camera, camera_from_world: &Pose, origin: &LocalOrigin) -> ProjectParams {
    let m = origin.sensor_from_local_f32(camera_from_world);
    let (model, intrinsics, k) = match &camera.model {
        CameraModel::Pinhole { intrinsics, distortion: d } => {
            (MODEL_PINHOLE, Some(*intrinsics), [d.k1, d.k2, d.p1, d.p2, d.k3, d.k4, d.k5, d.k6])
        }
        CameraModel::Fisheye { intrinsics, distortion: d } => {
            (MODEL_FISHEYE, Some(*intrinsics), [d.k1, d.k2, 0.0, 0.0, d.k3, d.k4, 0.0, 0.0])
        }
        CameraModel::Equirectangular => (MODEL_EQUIRECTANGULAR, None, [0.0; 8]),
    };
    let (fx, fy, cx, cy) = intrinsics.map_or((0.0, 0.0, 0.0, 0.0), |i| (i.fx, i.fy, i.cx, i.cy));
    // Fisheye k3/k4 travel in the Brown-Conrady k3/k4 slots, which the shader reads for that model.
    let (k3, k4) = (k[4], k[5]);
    ProjectParams {
        camera_from_local: m.to_cols_array_2d(),
        fx: fx as f32,
        fy: fy as f32,
        cx: cx as f32,
        cy: cy as f32,
        k1: k[0] as f32,
        k2: k[1] as f32,
        p1: k[2] as f32,
        p2: k[3] as f32,
        k3: k3 as f32,
        k4: k4 as f32,
        k5: k[6] as f32,
        k6: k[7] as f32,
        width_px: camera.width_px as f32,
        height_px: camera.height_px as f32,
        min_depth_m: camera.min_depth_m as f32,
        max_range_m: camera.max_range_m.min(f64::from(f32::MAX)) as f32,
        max_normalized_radius: camera.max_normalized_radius().min(f64::from(f32::MAX)) as f32,
        model,
        point_count: 0,
        _pad: 0,
    }
}

/// Project mapping-frame points into one image. `gpu` = Some runs the WGSL kernel (chunked under
/// the binding limit), None the CPU twin; both give one [`ProjectedPoint`] per input, in order.
/// The local origin is the camera centre: f32 only sees offsets from it, so the relative error of a
/// camera-frame coordinate stays ~1e-7 whatever the mapping frame (UTM northings are ~4e6 m).
pub fn project_world_points(
    gpu: Option<(&GpuContext, &ProjectPointsPipeline)>,
    camera: &Camera,
    camera_from_world: &Pose,
    points_in_world: &[DVec3],
) -> Result<Vec<ProjectedPoint>> {
    if !camera_from_world.is_finite() {
        return Err(Error::InvalidInput("camera_from_world pose is not finite".into()));
    }
    let origin = LocalOrigin::new(camera_from_world.inverse().translation);
    let params = project_params(camera, camera_from_world, &origin);
    let points_local: Vec<f32> = points_in_world.iter().flat_map(|p| origin.to_local_f32(*p).to_array()).collect();
    match gpu {
        Some((ctx, pipeline)) => pipeline.dispatch(ctx, &params, &points_local),
        None => {
            let mut out = vec![
                ProjectedPoint { u_px: f32::NAN, v_px: f32::NAN, depth_m: f32::NAN, code: u32::MAX };
                points_in_world.len()
            ];
            cpu::project_points::project_points(&params, &points_local, &mut out);
            Ok(out)
        }
    }
}
