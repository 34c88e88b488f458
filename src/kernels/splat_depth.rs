//! `splat_depth` pipeline: projected points -> z-buffer of f32 depth bits via u32 atomicMin, chunked.

use bytemuck::{Pod, Zeroable};

use crate::gpu::{
    map_bytes_within_binding, read_buffer, storage_buffer_from, storage_buffer_with_sentinel, uniform_buffer,
    ComputeKernel, GpuContext,
};
use crate::kernels::project_points::{ProjectPointsPipeline, ProjectedPoint};
use crate::Result;

/// The kernel's WGSL: the shared splat footprint, then `splat_depth.wgsl`.
pub const WGSL: &str =
    concat!(include_str!("../../shaders/shared/splat_footprint.wgsl"), include_str!("../../shaders/splat_depth.wgsl"));

/// Pixel offsets the growth table covers (0..=32, the largest splat radius), padded to vec4s.
pub const GROWTH_SLOTS: usize = 36;

/// Uniform parameters. Keep in sync with shaders/splat_depth.wgsl (SplatParams).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct SplatParams {
    /// Depth map width, pixels.
    pub width_px: u32,
    /// Depth map height, pixels.
    pub height_px: u32,
    /// Each point covers the (2r+1)^2 square of pixels around its own pixel.
    pub splat_radius_px: u32,
    /// Points in this dispatch (set per chunk).
    pub point_count: u32,
    /// Sloped splat: at offset (dx, dy) a point writes `(depth * growth[|dx|]) * growth[|dy|]`
    /// ([`depth_growth_table`]; all 1 = flat splat), `growth[k / 4][k % 4]`.
    pub growth: [[f32; 4]; GROWTH_SLOTS / 4],
}
const _: () = assert!(std::mem::size_of::<SplatParams>() == 160);

impl SplatParams {
    /// A flat splat (growth 1 at every offset) of radius `splat_radius_px` on a `width_px x height_px` map.
    pub fn new(width_px: u32, height_px: u32, splat_radius_px: u32) -> Self {
        Self { width_px, height_px, splat_radius_px, point_count: 0, growth: depth_growth_table(0.0) }
    }

    /// The same splat, sloped by `depth_growth_per_px` (see [`depth_growth_table`]).
    pub fn with_depth_growth(self, depth_growth_per_px: f32) -> Self {
        Self { growth: depth_growth_table(depth_growth_per_px), ..self }
    }

    /// The growth factor at pixel offset `k` (1 beyond the table).
    pub fn growth_at(&self, k: u32) -> f32 {
        growth_at(&self.growth, k)
    }
}

/// The growth factors of a sloped splat: `growth[k] = f32(1 + g k)` for pixel offsets k (computed in
/// f64, rounded once), `g = depth_growth_per_px` (0 = flat: every factor exactly 1). A surface seen
/// at incidence angle theta from its normal changes depth by about `depth * tan(theta) / f_px` per
/// pixel, so `g = tan(max incidence) / f_px` keeps such surfaces from hiding themselves.
pub fn depth_growth_table(depth_growth_per_px: f32) -> [[f32; 4]; GROWTH_SLOTS / 4] {
    let mut table = [[1.0f32; 4]; GROWTH_SLOTS / 4];
    for (k, slot) in table.iter_mut().flatten().enumerate() {
        *slot = (1.0 + f64::from(depth_growth_per_px) * k as f64) as f32;
    }
    table
}

/// `table[k / 4][k % 4]`, 1 beyond the table.
pub fn growth_at(table: &[[f32; 4]; GROWTH_SLOTS / 4], k: u32) -> f32 {
    table.get(k as usize / 4).map_or(1.0, |v| v[k as usize % 4])
}

/// The depth a point at `depth_m` writes at factors `growth_x`, `growth_y`: `(d * gx) * gy` in f32,
/// the kernels' order (shared/splat_footprint.wgsl grown_depth).
pub fn grown_depth(depth_m: f32, growth_x: f32, growth_y: f32) -> f32 {
    (depth_m * growth_x) * growth_y
}

/// Depth bits of a pixel no point reached: the buffers' sentinel (a NaN pattern, above every
/// positive float, so atomicMin replaces it with any real depth).
pub const EMPTY_DEPTH_BITS: u32 = u32::MAX;

const WORKGROUP_SIZE: u32 = 256;
const INPUT_BYTES_PER_POINT: u64 = std::mem::size_of::<ProjectedPoint>() as u64;
const BYTES_PER_PIXEL: u64 = 4;

/// The compiled pipeline (with the `project_points` pipeline that feeds it); reusable for any
/// number of depth maps.
pub struct SplatDepthPipeline {
    kernel: ComputeKernel,
    project: ProjectPointsPipeline,
    max_points_per_dispatch: usize,
    max_binding_bytes: u64,
}

impl SplatDepthPipeline {
    /// Compile the kernel on `ctx`.
    pub fn new(ctx: &GpuContext) -> Result<Self> {
        let kernel = ComputeKernel::new(ctx, "splat_depth", WGSL)?;
        let max_binding_bytes = ctx.max_binding_bytes();
        let max_points_per_dispatch = ctx.max_items_per_dispatch(INPUT_BYTES_PER_POINT, WORKGROUP_SIZE);
        let project = ProjectPointsPipeline::new(ctx)?;
        Ok(Self { kernel, project, max_points_per_dispatch, max_binding_bytes })
    }

    /// The projection pipeline compiled beside this one, for the points that feed the splat.
    pub fn project_pipeline(&self) -> &ProjectPointsPipeline {
        &self.project
    }

    /// Points per dispatch (bounded by the storage binding and workgroup-count limits).
    pub fn max_points_per_dispatch(&self) -> usize {
        self.max_points_per_dispatch
    }

    /// Splat `projected` into a `width_px * height_px` map (row-major) and return its depth bits;
    /// [`EMPTY_DEPTH_BITS`] where no point landed. The map stays on the device across chunks.
    pub fn dispatch(&self, ctx: &GpuContext, params: &SplatParams, projected: &[ProjectedPoint]) -> Result<Vec<u32>> {
        let map = self.splat_to_buffer(ctx, params, projected)?;
        let bytes = read_buffer(&ctx.device, &ctx.queue, &map, map.size())?;
        Ok(bytemuck::pod_collect_to_vec(&bytes))
    }

    /// [`Self::dispatch`] without the readback: the map stays on the device for the next kernel
    /// (`visibility_sample` reads it as plain u32 depth bits).
    pub fn splat_to_buffer(
        &self,
        ctx: &GpuContext,
        params: &SplatParams,
        projected: &[ProjectedPoint],
    ) -> Result<wgpu::Buffer> {
        let map_bytes = map_bytes_within_binding(
            "depth map",
            params.width_px,
            params.height_px,
            BYTES_PER_PIXEL,
            self.max_binding_bytes,
        )?;
        let device = &ctx.device;
        let depth = storage_buffer_with_sentinel(device, "splat_depth map", map_bytes);
        for chunk in projected.chunks(self.max_points_per_dispatch.max(1)) {
            let count = chunk.len() as u32;
            let chunk_params = SplatParams { point_count: count, ..*params };
            let uniform = uniform_buffer(device, "splat_depth params", &chunk_params);
            let input = storage_buffer_from(device, "splat_depth input", chunk);
            let bind_group = self.kernel.bind(ctx, &[&uniform, &input, &depth]);
            self.kernel.dispatch(ctx, &bind_group, count.div_ceil(WORKGROUP_SIZE));
        }
        Ok(depth)
    }
}
