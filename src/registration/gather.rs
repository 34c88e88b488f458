//! One ICP pass: correspondences (nearest target point within the radius) and the normal-equation
//! sums of both metrics, chunked over the source and combined in chunk order.

use glam::DVec3;
use rayon::prelude::*;

use super::correspondence_cache::{CacheSlot, CorrespondenceCache};
use super::sums::{Accumulate, IterationSums, Sums};
use super::target::IcpTarget;
use crate::geometry::Pose;
use crate::Result;

/// Source points per rayon task; partial sums are combined in chunk order (deterministic).
const CHUNK_POINTS: usize = 512;

fn huber_weight(residual_m: f64, delta_m: Option<f64>) -> f64 {
    // IRLS weight of the Huber loss: 1 inside the threshold, delta / |r| outside.
    match delta_m {
        Some(d) if residual_m.abs() > d => d / residual_m.abs(),
        _ => 1.0,
    }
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

/// Correspondences and sums at `pose`, linearised about `anchor_m`: transform, query the target's
/// grid and accumulate in one pass per chunk. Answers the cache certifies unchanged since the last
/// iteration are not searched again (they equal a fresh search's).
fn gather(
    source_m: &[DVec3],
    target: &IcpTarget,
    cache: Option<&CorrespondenceCache>,
    pose: &Pose,
    anchor_m: DVec3,
    mode: Accumulate,
    huber: Option<f64>,
) -> Sums {
    let grid = target.grid();
    let fused = |chunk: &[DVec3], slots: Option<&mut [CacheSlot]>| {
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
    let partials: Vec<Sums> = cache
        .and_then(|c| {
            c.with_slots(source_m.len(), |slots| {
                source_m
                    .par_chunks(CHUNK_POINTS)
                    .zip(slots.par_chunks_mut(CHUNK_POINTS))
                    .map(|(chunk, slots)| fused(chunk, Some(slots)))
                    .collect()
            })
        })
        .unwrap_or_else(|| source_m.par_chunks(CHUNK_POINTS).map(|chunk| fused(chunk, None)).collect());
    // Chunk order, whatever the thread count.
    let mut total = Sums::default();
    for p in &partials {
        total.add(p);
    }
    total
}

/// [`gather`] on the CPU (f64, the target's voxel hash), caching the grid's answers unless told not to.
pub(crate) struct CpuSums<'a> {
    source_m: &'a [DVec3],
    target: &'a IcpTarget,
    cache: Option<CorrespondenceCache>,
}

impl<'a> CpuSums<'a> {
    pub fn new(source_m: &'a [DVec3], target: &'a IcpTarget, reuse_correspondences: bool) -> Self {
        let cache = reuse_correspondences.then(|| CorrespondenceCache::new(source_m.len()));
        Self { source_m, target, cache }
    }
}

impl IterationSums for CpuSums<'_> {
    fn sums(&self, pose: &Pose, anchor_m: DVec3, mode: Accumulate, huber_delta_m: Option<f64>) -> Result<Sums> {
        Ok(gather(self.source_m, self.target, self.cache.as_ref(), pose, anchor_m, mode, huber_delta_m))
    }
}
