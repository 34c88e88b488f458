//! Exact nearest neighbours across ICP iterations without searching again: each source point keeps
//! where it was last searched, the answer and its clearance (a lower bound on the distance from that
//! position to every other target point, [`VoxelHashGrid::nearest_with_clearance`]).
//!
//! After the point moves by `delta`, every other target point is at least `clearance - delta` away
//! (triangle inequality), so when the old answer is now nearer than that it is still the unique
//! nearest point: the same answer as a fresh search, ties included. Late ICP iterations move points
//! by millimetres against clearances of centimetres, so most queries cost one distance.

use std::cell::RefCell;

use glam::DVec3;

use super::voxel_hash::VoxelHashGrid;
use crate::geometry::voxel_hash_layout::NO_NEIGHBOUR;

/// Relative margin on the certificate against the rounding of the three lengths it compares.
const MARGIN: f64 = 1e-9;

/// One source point's last full search.
#[derive(Debug, Clone, Copy)]
pub(crate) struct CacheSlot {
    /// Where the point was searched, metres.
    at_m: DVec3,
    /// The answer (NO_NEIGHBOUR when none).
    index: u32,
    /// No other target point (no point at all, without an answer) was nearer to `at_m` than this,
    /// metres; 0 = never searched.
    clearance_m: f64,
}

const NEVER: CacheSlot = CacheSlot { at_m: DVec3::ZERO, index: NO_NEIGHBOUR, clearance_m: 0.0 };

/// The per-source-point cache of one ICP run (one stage), indexed like the source cloud.
#[derive(Debug)]
pub(crate) struct CorrespondenceCache {
    slots: RefCell<Vec<CacheSlot>>,
}

impl CorrespondenceCache {
    /// An empty cache for `source_points` points.
    pub fn new(source_points: usize) -> Self {
        Self { slots: RefCell::new(vec![NEVER; source_points]) }
    }

    /// Run `f` with the slots of the source points, when the cache is not in use already and has
    /// one slot per source point (else None: the caller searches without it).
    pub fn with_slots<R>(&self, source_points: usize, f: impl FnOnce(&mut [CacheSlot]) -> R) -> Option<R> {
        // Already borrowed (a nested gather) is not an error: the caller then searches uncached.
        let mut slots = self.slots.try_borrow_mut().ok()?;
        (slots.len() == source_points).then(|| f(&mut slots))
    }
}

impl CacheSlot {
    /// The nearest target point of `grid` (whose points are `target_m`) to `query_m` within the
    /// grid's radius: [`VoxelHashGrid::nearest`]'s answer, from the cache when it certifies it.
    #[inline]
    pub fn nearest(&mut self, grid: &VoxelHashGrid, target_m: &[DVec3], query_m: DVec3) -> Option<u32> {
        let moved_m = (query_m - self.at_m).length();
        let radius_m = grid.radius_m();
        match target_m.get(self.index as usize) {
            Some(&q) => {
                // The same expression as the grid's scan, so the radius test is bit-identical.
                let distance_sq_m2 = (query_m - q).length_squared();
                if (distance_sq_m2.sqrt() + moved_m) * (1.0 + MARGIN) < self.clearance_m {
                    return (distance_sq_m2 <= radius_m * radius_m).then_some(self.index);
                }
            }
            // No answer last time: still none while every point stays beyond the radius.
            None if (radius_m + moved_m) * (1.0 + MARGIN) < self.clearance_m => return None,
            None => {}
        }
        let (hit, clearance_m) = grid.nearest_with_clearance(query_m);
        *self = CacheSlot { at_m: query_m, index: hit.map_or(NO_NEIGHBOUR, |h| h.index), clearance_m };
        hit.map(|h| h.index)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cached_answers_equal_fresh_searches_while_queries_drift() {
        // A jittered lattice (distinct distances) and queries drifting by 0-4 mm per step, some
        // jumping: every answer must be the plain search's, and most must come from the cache.
        let target: Vec<DVec3> = (0..4000)
            .map(|i| {
                let (x, y, z) = ((i % 20) as f64, ((i / 20) % 20) as f64, (i / 400) as f64);
                DVec3::new(x, y, z) * 0.25 + DVec3::new((i * 37 % 11) as f64, (i * 13 % 7) as f64, 0.0) * 0.004
            })
            .collect();
        let grid = VoxelHashGrid::new(&target, 0.75).expect("grid");
        let mut queries: Vec<DVec3> = target.iter().step_by(5).map(|&p| p + DVec3::new(0.07, 0.03, 0.05)).collect();
        let mut slots = vec![NEVER; queries.len()];
        let (mut total, mut cached) = (0usize, 0usize);
        for step in 0..30 {
            for (k, (q, slot)) in queries.iter_mut().zip(&mut slots).enumerate() {
                let drift = DVec3::new(((k + step) % 5) as f64, ((k * 3 + step) % 4) as f64, 1.0) * 1e-3;
                *q += if (k + step) % 97 == 0 { DVec3::new(0.4, -0.3, 0.2) } else { drift };
                let searched_before = slot.at_m;
                let got = slot.nearest(&grid, &target, *q);
                assert_eq!(got, grid.nearest(*q).map(|h| h.index), "step {step} query {k}");
                total += 1;
                cached += usize::from(slot.at_m == searched_before && got.is_some());
            }
        }
        assert!(cached > total / 2, "only {cached} of {total} answers came from the cache");
    }
}
