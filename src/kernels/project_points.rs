//! `project_points` pipeline: local-origin points through one camera, chunked under the binding limit.

use bytemuck::{Pod, Zeroable};

use crate::gpu::{
    read_buffer, storage_buffer_from, storage_buffer_with_sentinel, uniform_buffer, ComputeKernel, GpuContext,
};
use crate::{Error, Result};

/// The kernel's WGSL.
pub const WGSL: &str = include_str!("../../shaders/project_points.wgsl");

/// Uniform parameters. Keep in sync with shaders/project_points.wgsl (ProjectParams).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct ProjectParams {
    /// Column-major `camera_from_local`, composed in f64 on the host and rounded once.
    pub camera_from_local: [[f32; 4]; 4],
    pub fx: f32,
    pub fy: f32,
    pub cx: f32,
    pub cy: f32,
    pub k1: f32,
    pub k2: f32,
    pub p1: f32,
    pub p2: f32,
    pub k3: f32,
    pub k4: f32,
    pub k5: f32,
    pub k6: f32,
    pub width_px: f32,
    pub height_px: f32,
    pub min_depth_m: f32,
    pub max_range_m: f32,
    pub max_normalized_radius: f32,
    /// 0 pinhole, 1 fisheye, 2 equirectangular.
    pub model: u32,
    pub point_count: u32,
    pub _pad: u32,
}
const _: () = assert!(std::mem::size_of::<ProjectParams>() == 144);

/// One output per point. Keep in sync with shaders/project_points.wgsl (ProjectedPoint).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct ProjectedPoint {
    /// Pixel column (OpenCV convention: top-left pixel centre at 0); -1 when rejected before the lens.
    pub u_px: f32,
    /// Pixel row.
    pub v_px: f32,
    /// z in the camera frame (range for equirectangular), metres.
    pub depth_m: f32,
    /// 0 = projected inside the image, else a `camera::RejectReason` code; u32::MAX = not written.
    pub code: u32,
}
const _: () = assert!(std::mem::size_of::<ProjectedPoint>() == 16);

/// Model codes shared with WGSL.
pub const MODEL_PINHOLE: u32 = 0;
/// Kannala-Brandt fisheye.
pub const MODEL_FISHEYE: u32 = 1;
/// 360-degree equirectangular panorama.
pub const MODEL_EQUIRECTANGULAR: u32 = 2;

const WORKGROUP_SIZE: u32 = 256;
/// Bytes per input point (xyz f32).
const INPUT_BYTES_PER_POINT: u64 = 12;
/// Bytes per output point.
const OUTPUT_BYTES_PER_POINT: u64 = std::mem::size_of::<ProjectedPoint>() as u64;

/// The compiled pipeline; reusable for any number of dispatches.
pub struct ProjectPointsPipeline {
    kernel: ComputeKernel,
    max_points_per_dispatch: usize,
}

impl ProjectPointsPipeline {
    /// Compile the kernel on `ctx`.
    pub fn new(ctx: &GpuContext) -> Result<Self> {
        let kernel = ComputeKernel::new(ctx, "project_points", WGSL)?;
        // Outputs are the largest binding.
        let max_points_per_dispatch = ctx.max_items_per_dispatch(OUTPUT_BYTES_PER_POINT, WORKGROUP_SIZE);
        Ok(Self { kernel, max_points_per_dispatch })
    }

    /// Points per dispatch (bounded by the storage binding limit: 128 MiB on lavapipe).
    pub fn max_points_per_dispatch(&self) -> usize {
        self.max_points_per_dispatch
    }

    /// Project `points_local` (xyz triplets, local origin) with `params` (its `point_count` is set
    /// per chunk). Returns one [`ProjectedPoint`] per input point, in input order.
    pub fn dispatch(
        &self,
        ctx: &GpuContext,
        params: &ProjectParams,
        points_local: &[f32],
    ) -> Result<Vec<ProjectedPoint>> {
        if points_local.len() % 3 != 0 {
            return Err(Error::InvalidInput(format!(
                "{} floats is not a whole number of xyz points",
                points_local.len()
            )));
        }
        let total = points_local.len() / 3;
        let mut out = Vec::with_capacity(total);
        for chunk in points_local.chunks(self.max_points_per_dispatch * 3) {
            out.extend(self.dispatch_chunk(ctx, params, chunk)?);
        }
        Ok(out)
    }

    fn dispatch_chunk(&self, ctx: &GpuContext, params: &ProjectParams, chunk: &[f32]) -> Result<Vec<ProjectedPoint>> {
        let count = chunk.len() / 3;
        let chunk_params = ProjectParams { point_count: count as u32, ..*params };
        let device = &ctx.device;
        let uniform = uniform_buffer(device, "project_points params", &chunk_params);
        let input = storage_buffer_from(device, "project_points input", chunk);
        debug_assert_eq!(input.size(), count as u64 * INPUT_BYTES_PER_POINT);
        let output_bytes = count as u64 * OUTPUT_BYTES_PER_POINT;
        let output = storage_buffer_with_sentinel(device, "project_points output", output_bytes);
        let bind_group = self.kernel.bind(ctx, &[&uniform, &input, &output]);
        self.kernel.dispatch(ctx, &bind_group, (count as u32).div_ceil(WORKGROUP_SIZE));
        let bytes = read_buffer(device, &ctx.queue, &output, output_bytes)?;
        Ok(bytemuck::pod_collect_to_vec(&bytes))
    }
}
