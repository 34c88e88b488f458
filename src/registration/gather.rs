//! One ICP pass: correspondences (nearest target point within the radius) and the normal-equation
//! sums of both metrics, chunked over the source and combined in chunk order.

use glam::DVec3;
use rayon::prelude::*;

use super::correspondence_cache::{CacheSlot, CorrespondenceCache};
use super::icp::IcpTarget;
use super::sums::Sums;
use super::voxel_hash::{NearestNeighbours, VoxelHashGrid};
use crate::geometry::Pose;
use crate::{Error, Result};

/// Source points per rayon task; partial sums are combined in chunk order (deterministic).
const CHUNK_POINTS: usize = 512;

fn huber_weight(residual_m: f64, delta_m: Option<f64>) -> f64 {
    // IRLS weight of the Huber loss: 1 inside the threshold, delta / |r| outside.
    match delta_m {
        Some(d) if residual_m.abs() > d => d / residual_m.abs(),
        _ => 1.0,
    }
}

/// What [`gather`] accumulates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Accumulate {
    /// Point-to-plane normal equations.
    Plane,
    /// Horn's sums only (a point-to-point iteration).
    Horn,
    /// Horn's sums and the point-to-point `J^T J` (the final degeneracy check).
    HornAndJtj,
}

/// Add one correspondence `p_t -> index` to `s`.
#[inline]
fn accumulate(
    s: &mut Sums,
    target: &IcpTarget,
    p_t: DVec3,
    index: u32,
    anchor_m: DVec3,
    mode: Accumulate,
    huber: Option<f64>,
) {
    let q = target.points_m()[index as usize];
    let normal = target.normals()[index as usize];
    if mode == Accumulate::Plane && normal.is_none() {
        return;
    }
    let p_rel = p_t - anchor_m;
    // f64 distance whatever the backend (the GPU's f32 answer only picks the index).
    let distance_sq_m2 = (p_t - q).length_squared();
    s.count += 1;
    s.sum_sq_m2 += distance_sq_m2;
    match (mode, normal) {
        (Accumulate::Plane, Some(n)) => {
            // Point-to-plane residual r = n . (T p - q); d r / d(omega, v) = [(p - a) x n, n].
            let r = n.dot(p_t - q);
            let w = huber_weight(r, huber);
            s.weight += w;
            s.add_row(p_rel, n, r, w);
        }
        _ => {
            let w = huber_weight(distance_sq_m2.sqrt(), huber);
            s.weight += w;
            s.add_pair(p_rel, q - anchor_m, w);
            if mode == Accumulate::HornAndJtj {
                // Point-to-point rows J_k = [(p - a) x e_k, e_k], k = x, y, z (for J^T J only).
                for (k, e) in [DVec3::X, DVec3::Y, DVec3::Z].into_iter().enumerate() {
                    s.add_row(p_rel, e, (p_t - q)[k], w);
                }
            }
        }
    }
}

/// Correspondences and sums at `pose`, linearised about `anchor_m` (with `cache`, CPU-grid answers
/// certified unchanged since the last iteration are not searched again; the answers are the same).
#[expect(clippy::too_many_arguments, reason = "one gather pass of ICP; every input is distinct")]
fn gather(
    source_m: &[DVec3],
    target: &IcpTarget,
    nn: &dyn NearestNeighbours,
    cache: Option<&CorrespondenceCache>,
    pose: &Pose,
    anchor_m: DVec3,
    mode: Accumulate,
    huber: Option<f64>,
) -> Result<Sums> {
    let fused = |chunk: &[DVec3], slots: Option<&mut [CacheSlot]>, grid: &VoxelHashGrid| {
        let mut s = Sums::default();
        let mut add = |p_t: DVec3, hit: Option<u32>| {
            if let Some(index) = hit {
                accumulate(&mut s, target, p_t, index, anchor_m, mode, huber);
            }
        };
        match slots {
            Some(slots) => {
                for (&p, slot) in chunk.iter().zip(slots) {
                    let p_t = pose.transform_point(p);
                    add(p_t, slot.nearest(grid, target.points_m(), p_t));
                }
            }
            None => {
                for &p in chunk {
                    let p_t = pose.transform_point(p);
                    add(p_t, grid.nearest(p_t).map(|h| h.index));
                }
            }
        }
        s
    };
    let partials: Vec<Sums> = match nn.as_voxel_hash() {
        // CPU grid: transform, query and accumulate in one pass per chunk (no per-iteration buffers).
        Some(grid) => {
            let cached = cache.and_then(|c| {
                c.with_slots(source_m.len(), |slots| {
                    source_m
                        .par_chunks(CHUNK_POINTS)
                        .zip(slots.par_chunks_mut(CHUNK_POINTS))
                        .map(|(chunk, slots)| fused(chunk, Some(slots), grid))
                        .collect()
                })
            });
            match cached {
                Some(partials) => partials,
                None => source_m.par_chunks(CHUNK_POINTS).map(|chunk| fused(chunk, None, grid)).collect(),
            }
        }
        None => {
            let moved_m: Vec<DVec3> = source_m.par_iter().map(|&p| pose.transform_point(p)).collect();
            let hits = nn.nearest_indices(&moved_m)?;
            if hits.len() != moved_m.len() {
                return Err(Error::Gpu(format!("{} neighbour answers for {} queries", hits.len(), moved_m.len())));
            }
            moved_m
                .par_chunks(CHUNK_POINTS)
                .zip(hits.par_chunks(CHUNK_POINTS))
                .map(|(chunk, chunk_hits)| {
                    let mut s = Sums::default();
                    for (&p_t, &hit) in chunk.iter().zip(chunk_hits) {
                        if let Some(index) = hit {
                            accumulate(&mut s, target, p_t, index, anchor_m, mode, huber);
                        }
                    }
                    s
                })
                .collect()
        }
    };
    // Chunk order, whatever the thread count.
    let mut total = Sums::default();
    for p in &partials {
        total.add(p);
    }
    Ok(total)
}

/// Where an iteration's correspondences and sums come from: [`CpuSums`] or the GPU-resident
/// `icp_reduce` (`registration::gpu_icp`). `anchor_m` is always `pose * centroid(source)`.
pub(crate) trait IterationSums {
    fn sums(&self, pose: &Pose, anchor_m: DVec3, mode: Accumulate, huber_delta_m: Option<f64>) -> Result<Sums>;

    /// The smallest step `(metres, radians)` the sums resolve; convergence thresholds below it are
    /// raised to it (0 for f64 sums).
    fn resolution(&self) -> (f64, f64) {
        (0.0, 0.0)
    }
}

/// [`gather`] on the CPU with any nearest-neighbour backend, caching the grid's answers.
pub(crate) struct CpuSums<'a> {
    source_m: &'a [DVec3],
    target: &'a IcpTarget,
    nn: &'a dyn NearestNeighbours,
    cache: CorrespondenceCache,
}

impl<'a> CpuSums<'a> {
    pub fn new(source_m: &'a [DVec3], target: &'a IcpTarget, nn: &'a dyn NearestNeighbours) -> Self {
        Self { source_m, target, nn, cache: CorrespondenceCache::new(source_m.len()) }
    }
}

impl IterationSums for CpuSums<'_> {
    fn sums(&self, pose: &Pose, anchor_m: DVec3, mode: Accumulate, huber_delta_m: Option<f64>) -> Result<Sums> {
        gather(self.source_m, self.target, self.nn, Some(&self.cache), pose, anchor_m, mode, huber_delta_m)
    }
}
