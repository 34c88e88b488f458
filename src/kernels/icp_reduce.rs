//! `icp_reduce` pipeline: one ICP iteration on the GPU with source and target resident; per iteration
//! one 160-byte transform goes up and one packed set of sums (204 bytes) comes back.

use bytemuck::{Pod, Zeroable};
use glam::{DMat3, DQuat, DVec3};

use super::icp_reduce_partials::IcpReducePartialsPipeline;
use super::nn_voxel_hash::NnVoxelHashTarget;
use crate::geometry::voxel_hash_layout::NnParams;
use crate::gpu::{
    read_buffer, read_mapped, storage_buffer_from, storage_buffer_with_sentinel, uniform_buffer, ComputeKernel,
    GpuContext,
};
use crate::{Error, Result};

/// The kernel's WGSL: the shared voxel-hash search and sums tree, then `icp_reduce.wgsl`.
pub const WGSL: &str = concat!(
    include_str!("../../shaders/shared/voxel_hash_search.wgsl"),
    include_str!("../../shaders/shared/icp_sums_tree.wgsl"),
    include_str!("../../shaders/icp_reduce.wgsl")
);

/// Source points per workgroup, i.e. per partial (shared/icp_sums_tree.wgsl, SUMS_LANES).
pub const SUMS_LANES: usize = 64;
/// f32 words of [`IcpSums`]; the u32 count follows (SUM_FLOATS).
pub const SUM_FLOATS: usize = 50;
const SUMS_BYTES: u64 = std::mem::size_of::<IcpSums>() as u64;

/// What one iteration sums (IcpParams.mode in the shader).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum IcpReduceMode {
    /// Point-to-plane rows (correspondences whose target has no normal are not used).
    PointToPlane = 0,
    /// Horn's point-to-point sums.
    PointToPoint = 1,
    /// Horn's sums and the point-to-point `J^T J` (three rows per correspondence).
    PointToPointWithJtj = 2,
}

/// Per-iteration uniform. Keep in sync with shaders/icp_reduce.wgsl (IcpParams). The rotation and the
/// anchor are f32 pairs `hi + lo` (`lo = f32(value - hi)`), so their rounding is not one shared bias.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct IcpParams {
    /// Columns of the rotation `target_from_source` (w = 0).
    pub rotation_cols: [[f32; 4]; 3],
    /// Their low-order parts.
    pub rotation_lo_cols: [[f32; 4]; 3],
    /// The anchor (moved source centroid) in target-local metres (w = 0).
    pub anchor_local_m: [f32; 4],
    /// Its low-order part.
    pub anchor_local_lo_m: [f32; 4],
    /// The target's voxel hash parameters (`query_count` unused).
    pub grid: NnParams,
    /// [`IcpReduceMode`] as u32.
    pub mode: u32,
    /// 1 when `huber_delta_m` applies.
    pub use_huber: u32,
    /// Huber threshold on the residual, metres.
    pub huber_delta_m: f32,
    pub pad: u32,
}
const _: () = assert!(std::mem::size_of::<IcpParams>() == 160);

/// `(hi, lo)` f32 columns of a vector: `hi = f32(v)`, `lo = f32(v - hi)`.
fn split(v: DVec3) -> ([f32; 4], [f32; 4]) {
    let hi = v.as_vec3();
    let lo = (v - hi.as_dvec3()).as_vec3();
    ([hi.x, hi.y, hi.z, 0.0], [lo.x, lo.y, lo.z, 0.0])
}

impl IcpParams {
    /// The uniform for one iteration: rotation `target_from_source`, the anchor (the moved source
    /// centroid, `target_from_source * source_centroid`) minus the target's local origin, in f64 first.
    pub fn new(
        rotation: DQuat,
        anchor_local_m: DVec3,
        grid: NnParams,
        mode: IcpReduceMode,
        huber_delta_m: Option<f64>,
    ) -> Self {
        let m = DMat3::from_quat(rotation);
        let cols = [split(m.x_axis), split(m.y_axis), split(m.z_axis)];
        let (anchor_hi, anchor_lo) = split(anchor_local_m);
        Self {
            rotation_cols: cols.map(|c| c.0),
            rotation_lo_cols: cols.map(|c| c.1),
            anchor_local_m: anchor_hi,
            anchor_local_lo_m: anchor_lo,
            grid: NnParams { query_count: 0, ..grid },
            mode: mode as u32,
            use_huber: u32::from(huber_delta_m.is_some()),
            huber_delta_m: huber_delta_m.unwrap_or(0.0) as f32,
            pad: 0,
        }
    }
}

/// One resident source chunk's place in the cloud. Keep in sync with shaders/icp_reduce.wgsl (IcpChunk).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Pod, Zeroable)]
pub struct IcpChunk {
    /// Source points in the chunk.
    pub point_count: u32,
    /// Index of the chunk's first block among all blocks of the cloud.
    pub first_block: u32,
    pub pad: [u32; 2],
}
const _: () = assert!(std::mem::size_of::<IcpChunk>() == 16);

/// The packed sums of one block or one iteration, about the anchor `a`, with `p = T x - a` (moved
/// source point) and `e = q - T x` (target minus moved point). Keep in sync with
/// shaders/shared/icp_sums_tree.wgsl (the column list). Horn's `sum w q = sum_p + sum_e` and
/// `sum w p q^T = sum_pp + sum_pe` (sum_pp mirrored).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct IcpSums {
    /// `J^T W J` upper triangle, row-major (`i <= j`), twist `(omega, v)` about the anchor.
    pub jtj_upper: [f32; 21],
    /// `J^T W r`.
    pub jtr: [f32; 6],
    /// `sum |e|^2`, square metres.
    pub sum_sq_m2: f32,
    /// `sum w`.
    pub weight: f32,
    /// `sum w p`.
    pub sum_p: [f32; 3],
    /// `sum w e`.
    pub sum_e: [f32; 3],
    /// `sum w p p^T` upper triangle, row-major.
    pub sum_pp_upper: [f32; 6],
    /// `sum w p e^T`, row-major.
    pub sum_pe: [f32; 9],
    /// Correspondences used.
    pub count: u32,
}
const _: () = assert!(std::mem::size_of::<IcpSums>() == (SUM_FLOATS + 1) * 4);

impl IcpSums {
    /// From the f32 columns and the count.
    pub fn from_values(values: &[f32; SUM_FLOATS], count: u32) -> Self {
        let mut s = Self::zeroed();
        bytemuck::cast_slice_mut::<Self, f32>(std::slice::from_mut(&mut s))[..SUM_FLOATS].copy_from_slice(values);
        s.count = count;
        s
    }

    /// The f32 columns in packed order.
    pub fn values(&self) -> [f32; SUM_FLOATS] {
        let mut out = [0.0; SUM_FLOATS];
        out.copy_from_slice(&bytemuck::cast_slice::<Self, f32>(std::slice::from_ref(self))[..SUM_FLOATS]);
        out
    }
}

/// One source chunk on the device: whole blocks of [`SUMS_LANES`] points.
struct SourceChunk {
    bind_group: wgpu::BindGroup,
    correspondences: wgpu::Buffer,
    point_count: u32,
    block_count: u32,
}

/// A scale's clouds on the device: the target tables (shared with `nn_voxel_hash`), the target
/// normals and the source points, uploaded once; plus the per-iteration uniform and the sums.
pub struct IcpReduceResident {
    _target: NnVoxelHashTarget,
    grid: NnParams,
    params: wgpu::Buffer,
    chunks: Vec<SourceChunk>,
    partials_bind_group: wgpu::BindGroup,
    sums: wgpu::Buffer,
    staging: wgpu::Buffer,
    /// Bytes uploaded once (target tables, normals, source points).
    pub uploaded_bytes: u64,
    /// Bytes moved per iteration (the uniform up, the sums down).
    pub bytes_per_iteration: u64,
}

impl IcpReduceResident {
    /// Upload `normals_sorted` (in `target`'s sorted order, w = 1 valid) and `source_local` (source
    /// points minus the source centroid, w = 1 valid) beside the target tables. The source is cut into
    /// chunks of at most `max_points_per_chunk` points (rounded down to whole blocks; None = as large
    /// as a binding allows); the blocks, hence the sums, do not depend on the cut.
    pub fn upload(
        ctx: &GpuContext,
        pipeline: &IcpReducePipeline,
        target: NnVoxelHashTarget,
        normals_sorted: &[[f32; 4]],
        source_local: &[[f32; 4]],
        max_points_per_chunk: Option<usize>,
    ) -> Result<Self> {
        let (grid, [slots, points, indices]) = target.resident();
        if normals_sorted.len() as u64 * 16 != points.size() {
            return Err(Error::InvalidInput(format!(
                "icp_reduce: {} normals for {} target points",
                normals_sorted.len(),
                points.size() / 16
            )));
        }
        if source_local.is_empty() {
            return Err(Error::InvalidInput("icp_reduce: empty source".into()));
        }
        let limit = ctx.max_binding_bytes();
        let chunk_points = max_points_per_chunk.unwrap_or(usize::MAX).min(pipeline.max_points_per_chunk);
        let chunk_points = (chunk_points / SUMS_LANES).max(1) * SUMS_LANES;
        let block_count = source_local.len().div_ceil(SUMS_LANES);
        let partials_bytes = block_count as u64 * SUMS_BYTES;
        if partials_bytes > limit || normals_sorted.len() as u64 * 16 > limit {
            return Err(Error::InvalidInput(format!(
                "icp_reduce: {} source blocks or {} normals exceed the {limit}-byte binding",
                block_count,
                normals_sorted.len()
            )));
        }
        let device = &ctx.device;
        let normals = storage_buffer_from(device, "icp_reduce normals", normals_sorted);
        let params = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("icp_reduce params"),
            size: std::mem::size_of::<IcpParams>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let partials = storage_buffer_with_sentinel(device, "icp_reduce partials", partials_bytes);
        let mut chunks = Vec::new();
        for (k, chunk) in source_local.chunks(chunk_points).enumerate() {
            let source = storage_buffer_from(device, "icp_reduce source", chunk);
            let place = IcpChunk {
                point_count: chunk.len() as u32,
                first_block: (k * chunk_points / SUMS_LANES) as u32,
                pad: [0; 2],
            };
            let place_uniform = uniform_buffer(device, "icp_reduce chunk", &place);
            let correspondences =
                storage_buffer_with_sentinel(device, "icp_reduce correspondences", chunk.len() as u64 * 4);
            let buffers =
                [&params, slots, points, indices, &normals, &place_uniform, &source, &partials, &correspondences];
            let bind_group = pipeline.kernel.bind(ctx, &buffers);
            let block_count = chunk.len().div_ceil(SUMS_LANES) as u32;
            chunks.push(SourceChunk { bind_group, correspondences, point_count: place.point_count, block_count });
        }
        let sums = storage_buffer_with_sentinel(device, "icp_reduce sums", SUMS_BYTES);
        let partials_bind_group = pipeline.partials.bind(ctx, &partials, block_count as u32, &sums);
        let staging = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("icp_reduce staging"),
            size: SUMS_BYTES,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let uploaded_bytes = target.uploaded_bytes + (normals_sorted.len() + source_local.len()) as u64 * 16;
        let bytes_per_iteration = std::mem::size_of::<IcpParams>() as u64 + SUMS_BYTES;
        Ok(Self {
            _target: target,
            grid,
            params,
            chunks,
            partials_bind_group,
            sums,
            staging,
            uploaded_bytes,
            bytes_per_iteration,
        })
    }

    /// The target index each source point was matched to in the last dispatch (`u32::MAX` = none
    /// used), in source order. Diagnostics and tests: reads 4 bytes per point.
    pub fn read_correspondences(&self, ctx: &GpuContext) -> Result<Vec<u32>> {
        let mut out = Vec::new();
        for c in &self.chunks {
            let bytes = read_buffer(&ctx.device, &ctx.queue, &c.correspondences, u64::from(c.point_count) * 4)?;
            out.extend(bytemuck::pod_collect_to_vec::<u8, u32>(&bytes));
        }
        Ok(out)
    }
}

/// The compiled `icp_reduce` and `icp_reduce_partials` pipelines, reusable for any resident cloud.
pub struct IcpReducePipeline {
    kernel: ComputeKernel,
    partials: IcpReducePartialsPipeline,
    max_points_per_chunk: usize,
}

impl IcpReducePipeline {
    /// Compile both kernels on `ctx`.
    pub fn new(ctx: &GpuContext) -> Result<Self> {
        let kernel = ComputeKernel::new(ctx, "icp_reduce", WGSL)?;
        let by_binding = ctx.max_binding_bytes() / 16;
        let by_groups = u64::from(ctx.adapter.max_compute_workgroups_per_dimension) * SUMS_LANES as u64;
        let max_points_per_chunk = (by_binding.min(by_groups) as usize / SUMS_LANES) * SUMS_LANES;
        let partials = IcpReducePartialsPipeline::new(ctx)?;
        Ok(Self { kernel, partials, max_points_per_chunk })
    }

    /// One iteration: write `params`, run every chunk's blocks and the partials pass in one command
    /// buffer (no readback between them) and read back the packed sums.
    pub fn dispatch(&self, ctx: &GpuContext, resident: &IcpReduceResident, params: &IcpParams) -> Result<IcpSums> {
        if params.grid != (NnParams { query_count: 0, ..resident.grid }) {
            return Err(Error::InvalidInput("icp_reduce: params.grid is not the resident target's".into()));
        }
        ctx.queue.write_buffer(&resident.params, 0, bytemuck::bytes_of(params));
        let mut encoder =
            ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("icp_reduce") });
        {
            let mut pass = encoder
                .begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("icp_reduce"), timestamp_writes: None });
            pass.set_pipeline(&self.kernel.pipeline);
            for c in &resident.chunks {
                pass.set_bind_group(0, &c.bind_group, &[]);
                pass.dispatch_workgroups(c.block_count, 1, 1);
            }
            self.partials.encode(&mut pass, &resident.partials_bind_group);
        }
        encoder.copy_buffer_to_buffer(&resident.sums, 0, &resident.staging, 0, SUMS_BYTES);
        ctx.queue.submit([encoder.finish()]);
        let bytes = read_mapped(&ctx.device, &resident.staging)?;
        let sums: IcpSums = bytemuck::pod_read_unaligned(&bytes);
        Ok(sums)
    }
}
