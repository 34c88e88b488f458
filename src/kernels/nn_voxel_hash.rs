//! `nn_voxel_hash` pipeline: radius-bounded nearest neighbours on the GPU, target tables resident.

use bytemuck::{Pod, Zeroable};

use crate::geometry::voxel_hash_layout::{NnParams, NnSlot, NnVoxelHashTables};
use crate::gpu::{
    read_buffer, storage_buffer_from, storage_buffer_with_sentinel, uniform_buffer, ComputeKernel, GpuContext,
};
use crate::{Error, Result};

/// The kernel's WGSL: the shared voxel-hash search, then `nn_voxel_hash.wgsl`.
pub const WGSL: &str = concat!(
    include_str!("../../shaders/shared/voxel_hash_search.wgsl"),
    include_str!("../../shaders/nn_voxel_hash.wgsl")
);

/// One answer per query. Keep in sync with shaders/nn_voxel_hash.wgsl (NnHit).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct NnHit {
    /// Original target index; `u32::MAX` = no point within the radius.
    pub index: u32,
    /// Squared distance (f32, local frame), square metres; `NO_NEIGHBOUR_DISTANCE_SQ_M2` when none.
    pub distance_sq_m2: f32,
}
const _: () = assert!(std::mem::size_of::<NnHit>() == 8);

const WORKGROUP_SIZE: u32 = 256;
const QUERY_BYTES: u64 = 16;
const HIT_BYTES: u64 = std::mem::size_of::<NnHit>() as u64;

/// A target's tables on the device, uploaded once and reused by every query dispatch.
pub struct NnVoxelHashTarget {
    params: NnParams,
    slots: wgpu::Buffer,
    points: wgpu::Buffer,
    indices: wgpu::Buffer,
    /// Bytes uploaded by [`NnVoxelHashTarget::upload`].
    pub uploaded_bytes: u64,
}

impl NnVoxelHashTarget {
    /// Upload `tables` (each table must fit one storage binding).
    pub fn upload(ctx: &GpuContext, tables: &NnVoxelHashTables) -> Result<Self> {
        if tables.points_local.is_empty() {
            return Err(Error::InvalidInput("nn_voxel_hash: empty target".into()));
        }
        let limit = ctx.max_binding_bytes();
        let points_bytes = tables.points_local.len() as u64 * 16;
        let slot_bytes = tables.slots.len() as u64 * std::mem::size_of::<NnSlot>() as u64;
        if points_bytes > limit || slot_bytes > limit {
            return Err(Error::InvalidInput(format!(
                "nn_voxel_hash: target tables of {points_bytes} + {slot_bytes} bytes exceed the {limit}-byte binding"
            )));
        }
        let slots = storage_buffer_from(&ctx.device, "nn_voxel_hash slots", &tables.slots);
        let points = storage_buffer_from(&ctx.device, "nn_voxel_hash points", &tables.points_local);
        let indices = storage_buffer_from(&ctx.device, "nn_voxel_hash indices", &tables.indices);
        let uploaded_bytes = slot_bytes + points_bytes + tables.indices.len() as u64 * 4;
        Ok(Self { params: tables.params, slots, points, indices, uploaded_bytes })
    }

    /// Grid parameters (`query_count` 0) and the resident `(slots, points, indices)` buffers, for
    /// kernels that include `shared/voxel_hash_search.wgsl` (icp_reduce).
    pub(crate) fn resident(&self) -> (NnParams, [&wgpu::Buffer; 3]) {
        (self.params, [&self.slots, &self.points, &self.indices])
    }
}

/// The compiled pipeline; reusable for any number of targets and dispatches.
pub struct NnVoxelHashPipeline {
    kernel: ComputeKernel,
    max_queries_per_dispatch: usize,
}

impl NnVoxelHashPipeline {
    /// Compile the kernel on `ctx`.
    pub fn new(ctx: &GpuContext) -> Result<Self> {
        let kernel = ComputeKernel::new(ctx, "nn_voxel_hash", WGSL)?;
        let max_queries_per_dispatch = ctx.max_items_per_dispatch(QUERY_BYTES, WORKGROUP_SIZE);
        Ok(Self { kernel, max_queries_per_dispatch })
    }

    /// One hit per query (local f32 with w = 1, see `geometry::voxel_hash_layout::local_query`), in order.
    pub fn dispatch(
        &self,
        ctx: &GpuContext,
        target: &NnVoxelHashTarget,
        queries_local: &[[f32; 4]],
    ) -> Result<Vec<NnHit>> {
        let mut out = Vec::with_capacity(queries_local.len());
        for chunk in queries_local.chunks(self.max_queries_per_dispatch) {
            out.extend(self.dispatch_chunk(ctx, target, chunk)?);
        }
        Ok(out)
    }

    fn dispatch_chunk(&self, ctx: &GpuContext, target: &NnVoxelHashTarget, chunk: &[[f32; 4]]) -> Result<Vec<NnHit>> {
        let device = &ctx.device;
        let params = NnParams { query_count: chunk.len() as u32, ..target.params };
        let uniform = uniform_buffer(device, "nn_voxel_hash params", &params);
        let queries = storage_buffer_from(device, "nn_voxel_hash queries", chunk);
        let output_bytes = chunk.len() as u64 * HIT_BYTES;
        let output = storage_buffer_with_sentinel(device, "nn_voxel_hash hits", output_bytes);
        let buffers = [&uniform, &target.slots, &target.points, &target.indices, &queries, &output];
        let bind_group = self.kernel.bind(ctx, &buffers);
        self.kernel.dispatch(ctx, &bind_group, (chunk.len() as u32).div_ceil(WORKGROUP_SIZE));
        let bytes = read_buffer(device, &ctx.queue, &output, output_bytes)?;
        Ok(bytemuck::pod_collect_to_vec(&bytes))
    }
}
