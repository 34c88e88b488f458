//! Per-image depth maps (z-buffers) of a point cloud, for occlusion tests: GPU kernel or CPU twin.

use glam::{DVec2, DVec3};
use rayon::prelude::*;

use crate::camera::{Camera, CameraModel};
use crate::cpu;
use crate::fusion::projection::{project_params, project_world_points};
use crate::geometry::{LocalOrigin, Pose};
use crate::gpu::GpuContext;
use crate::kernels::project_points::{ProjectParams, ProjectPointsPipeline, ProjectedPoint};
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
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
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
    SplatParams::new(camera.width_px, camera.height_px, splat_radius_px)
}

/// The splat's preconditions: a radius up to [`MAX_SPLAT_RADIUS_PX`] and a non-empty image.
pub fn check_splat_inputs(camera: &Camera, splat_radius_px: u32) -> Result<()> {
    if splat_radius_px > MAX_SPLAT_RADIUS_PX {
        return Err(Error::InvalidInput(format!(
            "splat radius {splat_radius_px} px exceeds the maximum {MAX_SPLAT_RADIUS_PX} px"
        )));
    }
    if camera.width_px == 0 || camera.height_px == 0 {
        return Err(Error::InvalidInput(format!("camera is {}x{} px", camera.width_px, camera.height_px)));
    }
    Ok(())
}

/// Splat already-projected points (the `project_points` output for this camera) into a depth map;
/// `gpu` = Some runs the WGSL kernel, None the CPU twin. Both give identical maps for identical input.
pub fn splat_projected(
    gpu: Option<(&GpuContext, &SplatDepthPipeline)>,
    camera: &Camera,
    projected: &[ProjectedPoint],
    splat_radius_px: u32,
) -> Result<DepthMap> {
    splat_projected_sloped(gpu, camera, projected, splat_radius_px, 0.0)
}

/// [`splat_projected`] with the sloped splat of `depth_growth_per_px` ([`depth_growth_per_px`]).
pub fn splat_projected_sloped(
    gpu: Option<(&GpuContext, &SplatDepthPipeline)>,
    camera: &Camera,
    projected: &[ProjectedPoint],
    splat_radius_px: u32,
    depth_growth_per_px: f32,
) -> Result<DepthMap> {
    check_splat_inputs(camera, splat_radius_px)?;
    let params = sloped_splat_params(camera, splat_radius_px, depth_growth_per_px);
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

pub use super::point_bins::{BinnedPoints, PointBin, CULL_CELL_M};

/// One image's projection set-up: the kernel parameters, the local origin (camera centre, as
/// [`project_world_points`] uses) and a conservative frustum for culling bins.
#[derive(Debug, Clone)]
pub struct ImageView {
    params: ProjectParams,
    origin: LocalOrigin,
    camera_from_world: Pose,
    equirectangular: bool,
    min_depth_m: f64,
    max_range_m: f64,
    /// Unit normals of planes through the camera centre; a point is outside where `n.p > 0`.
    planes: Vec<DVec3>,
}

/// Pixels sampled along each image edge to bound the frustum.
const EDGE_SAMPLES: u32 = 32;

impl ImageView {
    /// Set up `camera` seen from `camera_from_world`.
    pub fn new(camera: &Camera, camera_from_world: &Pose) -> Result<Self> {
        if !camera_from_world.is_finite() {
            return Err(Error::InvalidInput("camera_from_world pose is not finite".into()));
        }
        let origin = LocalOrigin::new(camera_from_world.inverse().translation);
        let params = project_params(camera, camera_from_world, &origin);
        let equirectangular = matches!(camera.model, CameraModel::Equirectangular);
        let planes = if equirectangular { Vec::new() } else { frustum_planes(camera).unwrap_or_default() };
        let (min_depth_m, max_range_m) = (camera.min_depth_m, camera.max_range_m);
        Ok(Self {
            params,
            origin,
            camera_from_world: *camera_from_world,
            equirectangular,
            min_depth_m,
            max_range_m,
            planes,
        })
    }

    /// false only when no point of `bin` can project into the image (padded for f32 rounding).
    pub fn may_see(&self, bin: &PointBin) -> bool {
        let c = self.camera_from_world.transform_point(bin.centre_m);
        let range = c.length();
        let r = bin.radius_m * (1.0 + 1e-6) + 0.01 + 1e-4 * range;
        if !r.is_finite() || !range.is_finite() {
            return true;
        }
        let near = if self.equirectangular { range } else { c.z };
        !(near + r < self.min_depth_m || range - r > self.max_range_m || self.planes.iter().any(|n| n.dot(c) > r))
    }

    /// Project the bins of `points` this view may see, appending to `out` (bin by bin, in order;
    /// `scratch` is reused for the f32 local coordinates). Returns (bin index, offset in `out`).
    pub fn project_bins(
        &self,
        gpu: Option<(&GpuContext, &ProjectPointsPipeline)>,
        points: &BinnedPoints,
        scratch: &mut Vec<f32>,
        out: &mut Vec<ProjectedPoint>,
    ) -> Result<Vec<(usize, usize)>> {
        self.project_bin_list(gpu, &points.positions_m, &points.bins, scratch, out)
    }

    /// [`Self::project_bins`] over `bins` (ranges of `positions_m`, increasing and disjoint, e.g.
    /// a [`BinnedPoints`]' bins narrowed to a time window); empty bins are left out.
    pub fn project_bin_list(
        &self,
        gpu: Option<(&GpuContext, &ProjectPointsPipeline)>,
        positions_m: &[DVec3],
        bins: &[PointBin],
        scratch: &mut Vec<f32>,
        out: &mut Vec<ProjectedPoint>,
    ) -> Result<Vec<(usize, usize)>> {
        let mut kept = Vec::new();
        let base = out.len();
        let mut offset = base;
        for (i, bin) in bins.iter().enumerate().filter(|(_, b)| b.end > b.start && self.may_see(b)) {
            kept.push((i, offset));
            offset += bin.end - bin.start;
        }
        // The kept bins' local coordinates, filled in parallel (per point, so the same values
        // whatever the thread count): one disjoint xyz slice per bin.
        scratch.clear();
        scratch.resize((offset - base) * 3, 0.0);
        let mut jobs = Vec::with_capacity(kept.len());
        let mut rest = scratch.as_mut_slice();
        for &(i, _) in &kept {
            let slice = bins.get(i).and_then(|b| positions_m.get(b.start..b.end)).unwrap_or_default();
            let (head, tail) = std::mem::take(&mut rest).split_at_mut(slice.len() * 3);
            jobs.push((head, slice));
            rest = tail;
        }
        jobs.into_par_iter().with_min_len(16).for_each(|(xyz, slice)| {
            for (o, p) in xyz.chunks_exact_mut(3).zip(slice) {
                o.copy_from_slice(&self.origin.to_local_f32(*p).to_array());
            }
        });
        match gpu {
            Some((ctx, pipeline)) => out.extend(pipeline.dispatch(ctx, &self.params, scratch)?),
            None => {
                let unset = ProjectedPoint { u_px: f32::NAN, v_px: f32::NAN, depth_m: f32::NAN, code: u32::MAX };
                out.resize(offset, unset);
                cpu::project_points::project_points(&self.params, scratch, &mut out[base..]);
            }
        }
        Ok(kept)
    }
}

/// Planes bounding the rays of the image's border pixels (normalized-coordinate box, padded 5 %
/// + 0.01); None (no angular culling) where some border pixel has no ray.
fn frustum_planes(camera: &Camera) -> Option<Vec<DVec3>> {
    let (w, h) = (f64::from(camera.width_px), f64::from(camera.height_px));
    let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
    for k in 0..=EDGE_SAMPLES {
        let t = f64::from(k) / f64::from(EDGE_SAMPLES);
        let (x, y) = (-0.5 + t * w, -0.5 + t * h);
        for px in [DVec2::new(x, -0.5), DVec2::new(x, h - 0.5), DVec2::new(-0.5, y), DVec2::new(w - 0.5, y)] {
            // A border pixel without a ray (beyond a fisheye's domain) means no angular culling.
            let ray = camera.pixel_to_ray(px).ok()?;
            if ray.z.is_nan() || ray.z <= 1e-6 {
                return None;
            }
            let n = DVec2::new(ray.x / ray.z, ray.y / ray.z);
            (lo, hi) = (lo.min(n), hi.max(n));
        }
    }
    let pad = (hi - lo) * 0.05 + 0.01;
    let (lo, hi) = (lo - pad, hi + pad);
    let planes = [
        DVec3::new(1.0, 0.0, -hi.x),
        DVec3::new(-1.0, 0.0, lo.x),
        DVec3::new(0.0, 1.0, -hi.y),
        DVec3::new(0.0, -1.0, lo.y),
    ];
    planes.iter().all(|n| n.is_finite()).then(|| planes.iter().map(|n| n.normalize()).collect())
}

/// CPU depth map of `projected` with the same bits as the `splat_depth` twin (flat or sloped by
/// `depth_growth_per_px`), in O(points + pixels * r) ([`super::depth_map_separable`]).
pub fn splat_projected_cpu(
    camera: &Camera,
    projected: &[ProjectedPoint],
    splat_radius_px: u32,
    depth_growth_per_px: f32,
) -> Result<DepthMap> {
    check_splat_inputs(camera, splat_radius_px)?;
    let params = sloped_splat_params(camera, splat_radius_px, depth_growth_per_px);
    let bits = super::depth_map_separable::splat_separable_bits(&params, projected);
    Ok(DepthMap::from_depth_bits(camera.width_px, camera.height_px, &bits))
}

/// The depth growth per pixel that keeps a surface seen up to `max_incidence_deg` from its normal
/// from hiding itself in a sloped splat: `tan(theta) / f_px` (a surface at incidence theta changes
/// depth by about `depth * tan(theta) / f_px` per pixel), f_px the camera's smaller focal length
/// (`width / 2 pi` for equirectangular). 0 for an angle <= 0 (flat splat); capped at 89.9 deg.
pub fn depth_growth_per_px(camera: &Camera, max_incidence_deg: f64) -> f32 {
    if max_incidence_deg.is_nan() || max_incidence_deg <= 0.0 {
        return 0.0;
    }
    let f_px = match &camera.model {
        CameraModel::Pinhole { intrinsics, .. } | CameraModel::Fisheye { intrinsics, .. } => {
            intrinsics.fx.min(intrinsics.fy)
        }
        CameraModel::Equirectangular => f64::from(camera.width_px) / std::f64::consts::TAU,
    };
    let g = max_incidence_deg.min(89.9).to_radians().tan() / f_px.max(1e-9);
    if g.is_finite() {
        g.min(1.0) as f32
    } else {
        0.0
    }
}

/// CPU depth map of `points_in_world` seen from `camera_from_world`, sloped by `depth_growth_per_px`
/// (projection twin, then the separable splat).
pub fn project_and_splat_cpu(
    camera: &Camera,
    camera_from_world: &Pose,
    points_in_world: &[DVec3],
    splat_radius_px: u32,
    depth_growth_per_px: f32,
) -> Result<DepthMap> {
    let projected = project_world_points(None, camera, camera_from_world, points_in_world)?;
    splat_projected_cpu(camera, &projected, splat_radius_px, depth_growth_per_px)
}

/// Splat parameters for `camera` with the sloped splat of `depth_growth_per_px`.
pub fn sloped_splat_params(camera: &Camera, splat_radius_px: u32, depth_growth_per_px: f32) -> SplatParams {
    splat_params(camera, splat_radius_px).with_depth_growth(depth_growth_per_px)
}
