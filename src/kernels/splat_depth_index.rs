//! `splat_depth_index` pipeline: projected points -> per-pixel u64 (depth bits << 32 | point index)
//! via 64-bit atomicMin, chunked; only on adapters with SHADER_INT64_ATOMIC_MIN_MAX.

use bytemuck::{Pod, Zeroable};

use crate::gpu::{
    map_bytes_within_binding, read_buffer, storage_buffer_from, storage_buffer_with_sentinel, uniform_buffer,
    ComputeKernel, GpuContext,
};
use crate::kernels::project_points::ProjectedPoint;
use crate::kernels::splat_depth::{depth_growth_table, GROWTH_SLOTS};
use crate::{Error, Result};

/// The kernel's WGSL: the shared splat footprint, then `splat_depth_index.wgsl`.
pub const WGSL: &str = concat!(
    include_str!("../../shaders/shared/splat_footprint.wgsl"),
    include_str!("../../shaders/splat_depth_index.wgsl")
);

/// Uniform parameters. Keep in sync with shaders/splat_depth_index.wgsl (SplatIndexParams).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct SplatIndexParams {
    /// Map width, pixels.
    pub width_px: u32,
    /// Map height, pixels.
    pub height_px: u32,
    /// Each point covers the (2r+1)^2 square of pixels around its own pixel.
    pub splat_radius_px: u32,
    /// Points in this dispatch (set per chunk).
    pub point_count: u32,
    /// Index of the dispatch's first point in the whole list (set per chunk).
    pub first_index: u32,
    pub _pad: [u32; 3],
    /// As [`crate::kernels::splat_depth::SplatParams::growth`] (sloped splat).
    pub growth: [[f32; 4]; GROWTH_SLOTS / 4],
}
const _: () = assert!(std::mem::size_of::<SplatIndexParams>() == 176);

impl SplatIndexParams {
    /// A flat splat of radius `splat_radius_px`, first index 0.
    pub fn new(width_px: u32, height_px: u32, splat_radius_px: u32) -> Self {
        Self {
            width_px,
            height_px,
            splat_radius_px,
            point_count: 0,
            first_index: 0,
            _pad: [0; 3],
            growth: depth_growth_table(0.0),
        }
    }

    /// The same splat, sloped by `depth_growth_per_px` ([`depth_growth_table`]).
    pub fn with_depth_growth(self, depth_growth_per_px: f32) -> Self {
        Self { growth: depth_growth_table(depth_growth_per_px), ..self }
    }
}

/// Key of a pixel no point reached: the buffer's sentinel (depth half = `EMPTY_DEPTH_BITS`).
pub const EMPTY_DEPTH_INDEX: u64 = u64::MAX;

/// The key a point writes: its f32 depth bits in the high half, its index in the low half, so the
/// minimum is the nearest depth and, among equal depths, the lowest index.
pub fn depth_index_key(depth_m: f32, index: u32) -> u64 {
    u64::from(depth_m.to_bits()) << 32 | u64::from(index)
}

/// The depth bits of a key (what `splat_depth` stores for the same pixel).
pub fn key_depth_bits(key: u64) -> u32 {
    (key >> 32) as u32
}

/// The point index of a key (u32::MAX for [`EMPTY_DEPTH_INDEX`]).
pub fn key_point_index(key: u64) -> u32 {
    key as u32
}

const WORKGROUP_SIZE: u32 = 256;
const INPUT_BYTES_PER_POINT: u64 = std::mem::size_of::<ProjectedPoint>() as u64;
const BYTES_PER_PIXEL: u64 = 8;

/// The compiled pipeline; reusable for any number of maps.
pub struct SplatDepthIndexPipeline {
    kernel: ComputeKernel,
    max_points_per_dispatch: usize,
    max_binding_bytes: u64,
}

impl SplatDepthIndexPipeline {
    /// Compile the kernel on `ctx`; an error (not a panic) where the adapter lacks 64-bit atomic
    /// min/max or the driver rejects the shader: use the u32 `splat_depth` there.
    pub fn new(ctx: &GpuContext) -> Result<Self> {
        if !ctx.adapter.has_int64_atomic_min_max {
            return Err(Error::Gpu(format!(
                "{} has no SHADER_INT64_ATOMIC_MIN_MAX: splat_depth_index needs 64-bit atomicMin",
                ctx.adapter.name
            )));
        }
        let kernel = ComputeKernel::new(ctx, "splat_depth_index", WGSL)?;
        let max_binding_bytes = ctx.max_binding_bytes();
        let max_points_per_dispatch = ctx.max_items_per_dispatch(INPUT_BYTES_PER_POINT, WORKGROUP_SIZE);
        Ok(Self { kernel, max_points_per_dispatch, max_binding_bytes })
    }

    /// Points per dispatch (bounded by the storage binding and workgroup-count limits).
    pub fn max_points_per_dispatch(&self) -> usize {
        self.max_points_per_dispatch
    }

    /// The same pipeline with smaller dispatches (at least 1, at most the hardware bound), so tests
    /// can cross chunk boundaries with few points.
    pub fn with_max_points_per_dispatch(mut self, points: usize) -> Self {
        self.max_points_per_dispatch = points.clamp(1, self.max_points_per_dispatch);
        self
    }

    /// Splat `projected` (point i has index i) into a `width_px * height_px` map (row-major) of
    /// keys; [`EMPTY_DEPTH_INDEX`] where no point landed. The map stays on the device across chunks.
    pub fn dispatch(
        &self,
        ctx: &GpuContext,
        params: &SplatIndexParams,
        projected: &[ProjectedPoint],
    ) -> Result<Vec<u64>> {
        let map = self.splat_to_buffer(ctx, params, projected)?;
        let bytes = read_buffer(&ctx.device, &ctx.queue, &map, map.size())?;
        Ok(bytemuck::pod_collect_to_vec(&bytes))
    }

    /// Whether a `width_px * height_px` key map fits one storage binding.
    pub fn fits(&self, width_px: u32, height_px: u32) -> bool {
        map_bytes_within_binding("", width_px, height_px, BYTES_PER_PIXEL, self.max_binding_bytes).is_ok()
    }

    /// [`Self::dispatch`] without the readback: the key map stays on the device for the next
    /// kernel (`visibility_sample` reads it with `depth_words_per_pixel` = 2).
    pub fn splat_to_buffer(
        &self,
        ctx: &GpuContext,
        params: &SplatIndexParams,
        projected: &[ProjectedPoint],
    ) -> Result<wgpu::Buffer> {
        let map_bytes = map_bytes_within_binding(
            "depth-index map",
            params.width_px,
            params.height_px,
            BYTES_PER_PIXEL,
            self.max_binding_bytes,
        )?;
        // Index u32::MAX is the empty key's low half; every real index must stay below it.
        if projected.len() >= u32::MAX as usize {
            return Err(Error::InvalidInput(format!("{} points: indices must fit below u32::MAX", projected.len())));
        }
        let device = &ctx.device;
        let map = storage_buffer_with_sentinel(device, "splat_depth_index map", map_bytes);
        for (k, chunk) in projected.chunks(self.max_points_per_dispatch).enumerate() {
            let chunk_params = SplatIndexParams {
                point_count: chunk.len() as u32,
                first_index: (k * self.max_points_per_dispatch) as u32,
                ..*params
            };
            let uniform = uniform_buffer(device, "splat_depth_index params", &chunk_params);
            let input = storage_buffer_from(device, "splat_depth_index input", chunk);
            let bind_group = self.kernel.bind(ctx, &[&uniform, &input, &map]);
            self.kernel.dispatch(ctx, &bind_group, (chunk.len() as u32).div_ceil(WORKGROUP_SIZE));
        }
        Ok(map)
    }
}
