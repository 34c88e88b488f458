//! The GPU nearest-neighbour backend for ICP: the `nn_voxel_hash` kernel with the target tables
//! resident on the device; per iteration only the moved source points go up (16 B each) and the
//! indices come back (8 B each).

use glam::DVec3;

use super::voxel_hash::NearestNeighbours;
use crate::cpu::nn_voxel_hash::{build_tables, local_query};
use crate::gpu::GpuContext;
use crate::kernels::nn_voxel_hash::{NnVoxelHashPipeline, NnVoxelHashTarget};
use crate::registration::voxel_hash::NO_NEIGHBOUR;
use crate::Result;

/// A target cloud uploaded once, queried by every ICP iteration.
pub struct GpuVoxelHash<'a> {
    ctx: &'a GpuContext,
    pipeline: NnVoxelHashPipeline,
    target: NnVoxelHashTarget,
    origin_m: DVec3,
}

impl<'a> GpuVoxelHash<'a> {
    /// Build the tables over `target_m` (local origin = its first point) and upload them.
    pub fn new(ctx: &'a GpuContext, target_m: &[DVec3], radius_m: f64) -> Result<Self> {
        let origin_m = target_m.first().copied().unwrap_or(DVec3::ZERO);
        let tables = build_tables(target_m, origin_m, radius_m)?;
        let pipeline = NnVoxelHashPipeline::new(ctx)?;
        let target = NnVoxelHashTarget::upload(ctx, &tables)?;
        Ok(Self { ctx, pipeline, target, origin_m })
    }
}

impl NearestNeighbours for GpuVoxelHash<'_> {
    fn nearest_indices(&self, queries_m: &[DVec3]) -> Result<Vec<Option<u32>>> {
        let local: Vec<[f32; 4]> = queries_m.iter().map(|&q| local_query(q, self.origin_m)).collect();
        let hits = self.pipeline.dispatch(self.ctx, &self.target, &local)?;
        Ok(hits.into_iter().map(|h| (h.index != NO_NEIGHBOUR).then_some(h.index)).collect())
    }
}
