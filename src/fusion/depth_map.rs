//! Per-image depth maps (z-buffers) of a point cloud, for occlusion tests: GPU kernel or CPU twin.

use glam::DVec3;

use crate::camera::Camera;
use crate::cpu;
use crate::fusion::projection::project_world_points;
use crate::geometry::Pose;
use crate::gpu::GpuContext;
use crate::kernels::project_points::ProjectedPoint;
use crate::kernels::splat_depth::{SplatDepthPipeline, SplatParams, EMPTY_DEPTH_BITS};
use crate::{Error, Result};

/// Largest accepted splat radius: a 65x65 px square per point is already far past any useful
/// surface closing, and keeps the kernel's i32 pixel arithmetic far from overflow.
pub const MAX_SPLAT_RADIUS_PX: u32 = 32;

/// Nearest depth per pixel of one image, as seen by its camera.
#[derive(Debug, Clone, PartialEq)]
pub struct DepthMap {
    /// Width, pixels (the camera's).
    pub width_px: u32,
    /// Height, pixels.
    pub height_px: u32,
    /// Row-major depths in metres (z for pinhole/fisheye, range for equirectangular);
    /// `f32::INFINITY` where no point landed.
    pub depth_m: Vec<f32>,
}

/// How far behind the depth map a point may lie and still count as visible:
/// `tolerance_m = absolute_m + relative * depth_m` (of the point), so it grows with range, as the
/// LiDAR's range noise, the splat's footprint on slanted surfaces and f32 rounding do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DepthTolerance {
    /// Range-independent part, metres. Default 0.20 m (several times a VLP-16's ~3 cm range noise).
    pub absolute_m: f64,
    /// Fraction of the point's depth. Default 0.05 (5 %: 2.5 m at 50 m), for grazing surfaces
    /// (road) where a (2r+1)^2 splat spans a lot of depth. Measured on the simulated corridor
    /// (splat radius 3 px): 0.10 m + 2 % hid 28 % of the points from every camera; 0.20 m + 5 %
    /// leaves 17 % uncoloured with 0.7 % painted through.
    pub relative: f64,
}

impl Default for DepthTolerance {
    fn default() -> Self {
        Self { absolute_m: 0.20, relative: 0.05 }
    }
}

impl DepthTolerance {
    /// The tolerance at `depth_m`, metres.
    pub fn at_m(&self, depth_m: f64) -> f64 {
        self.absolute_m + self.relative * depth_m
    }
}

impl DepthMap {
    /// Build from the kernel's depth bits ([`EMPTY_DEPTH_BITS`] = no point).
    pub fn from_depth_bits(width_px: u32, height_px: u32, bits: &[u32]) -> Self {
        let depth_m =
            bits.iter().map(|&b| if b == EMPTY_DEPTH_BITS { f32::INFINITY } else { f32::from_bits(b) }).collect();
        Self { width_px, height_px, depth_m }
    }

    /// The depth at the pixel whose centre is nearest `(u_px, v_px)` (OpenCV convention); None
    /// outside the image, for non-finite input or where no point landed.
    pub fn depth_at(&self, u_px: f64, v_px: f64) -> Option<f32> {
        let (x, y) = ((u_px + 0.5).floor(), (v_px + 0.5).floor());
        if !(x >= 0.0 && y >= 0.0 && x < f64::from(self.width_px) && y < f64::from(self.height_px)) {
            return None;
        }
        let d = *self.depth_m.get(y as usize * self.width_px as usize + x as usize)?;
        d.is_finite().then_some(d)
    }

    /// Whether a point projecting to `(u_px, v_px)` at `depth_m` is not hidden: no stored depth is
    /// nearer than `depth_m - tol.at_m(depth_m)`. A pixel inside the image that no point reached
    /// hides nothing (true); outside the image or for a non-finite depth it is false.
    pub fn is_visible(&self, u_px: f64, v_px: f64, depth_m: f64, tol: &DepthTolerance) -> bool {
        let (x, y) = ((u_px + 0.5).floor(), (v_px + 0.5).floor());
        let inside = x >= 0.0 && y >= 0.0 && x < f64::from(self.width_px) && y < f64::from(self.height_px);
        if !inside || !depth_m.is_finite() {
            return false;
        }
        match self.depth_at(u_px, v_px) {
            Some(nearest_m) => depth_m <= f64::from(nearest_m) + tol.at_m(depth_m),
            None => true,
        }
    }

    /// Pixels some point reached.
    pub fn covered_pixel_count(&self) -> usize {
        self.depth_m.iter().filter(|d| d.is_finite()).count()
    }
}

/// Splat parameters for `camera` (the point count is set per dispatch).
pub fn splat_params(camera: &Camera, splat_radius_px: u32) -> SplatParams {
    SplatParams { width_px: camera.width_px, height_px: camera.height_px, splat_radius_px, point_count: 0 }
}

/// Splat already-projected points (the `project_points` output for this camera) into a depth map;
/// `gpu` = Some runs the WGSL kernel, None the CPU twin. Both give identical maps for identical input.
pub fn splat_projected(
    gpu: Option<(&GpuContext, &SplatDepthPipeline)>,
    camera: &Camera,
    projected: &[ProjectedPoint],
    splat_radius_px: u32,
) -> Result<DepthMap> {
    if splat_radius_px > MAX_SPLAT_RADIUS_PX {
        return Err(Error::InvalidInput(format!(
            "splat radius {splat_radius_px} px exceeds the maximum {MAX_SPLAT_RADIUS_PX} px"
        )));
    }
    if camera.width_px == 0 || camera.height_px == 0 {
        return Err(Error::InvalidInput(format!("camera is {}x{} px", camera.width_px, camera.height_px)));
    }
    let params = splat_params(camera, splat_radius_px);
    let bits = match gpu {
        Some((ctx, pipeline)) => pipeline.dispatch(ctx, &params, projected)?,
        None => {
            let cells = cpu::splat_depth::empty_depth_bits(&params);
            cpu::splat_depth::splat_depth(&params, projected, &cells);
            cells.into_iter().map(|c| c.into_inner()).collect()
        }
    };
    Ok(DepthMap::from_depth_bits(camera.width_px, camera.height_px, &bits))
}

/// Project `points_in_world` into one image and splat them; also returns the projections (one per
/// input point, in order) so callers can test the same points against the map without projecting
/// twice. The GPU path runs both kernels (`project_points`, `splat_depth`).
pub fn build_depth_map_and_projection(
    gpu: Option<(&GpuContext, &SplatDepthPipeline)>,
    camera: &Camera,
    camera_from_world: &Pose,
    points_in_world: &[DVec3],
    splat_radius_px: u32,
) -> Result<(DepthMap, Vec<ProjectedPoint>)> {
    let projection_gpu = gpu.map(|(ctx, pipeline)| (ctx, pipeline.project_pipeline()));
    let projected = project_world_points(projection_gpu, camera, camera_from_world, points_in_world)?;
    let map = splat_projected(gpu, camera, &projected, splat_radius_px)?;
    Ok((map, projected))
}

/// The depth map of `points_in_world` seen from `camera_from_world`: each point in its image writes
/// its depth into the `(2r+1)^2` square around its pixel (r = `splat_radius_px`) so that sparse
/// LiDAR surfaces close; the nearest depth per pixel wins.
pub fn build_depth_map(
    gpu: Option<(&GpuContext, &SplatDepthPipeline)>,
    camera: &Camera,
    camera_from_world: &Pose,
    points_in_world: &[DVec3],
    splat_radius_px: u32,
) -> Result<DepthMap> {
    build_depth_map_and_projection(gpu, camera, camera_from_world, points_in_world, splat_radius_px).map(|(m, _)| m)
}
