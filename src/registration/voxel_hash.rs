//! Nearest neighbours within a fixed radius through a voxel hash and a 27-cell scan (KISS-ICP style).
//!
//! The layout is the one a WGSL kernel would read: points sorted by cell, and an open-addressing hash
//! table of cells (key, start, count) with linear probing, all flat arrays built once per target cloud
//! and kept across ICP iterations.

use glam::DVec3;
use rayon::prelude::*;

use crate::geometry::key_packing::{sorted_packed, KeyPacking};
use crate::geometry::voxel_hash_layout::{cell_runs, floor_i64, free_slot, table_capacity, Neighbour, NO_NEIGHBOUR};
use crate::{Error, Result};

/// `1 - 1e-9`: squared gaps are shrunk by it so rounding never prunes a cell that holds the answer.
const SHRINK: f64 = 1.0 - 1e-9;

/// A voxel hash over a target cloud with cell edge = search radius, so a 27-cell scan is exhaustive.
#[derive(Debug, Clone)]
pub struct VoxelHashGrid {
    radius_m: f64,
    /// `capacity - 1`, capacity a power of two.
    mask: u32,
    /// Open-addressing table; a slot with `count == 0` is empty.
    slots: Vec<Slot>,
    /// Target points with their input index, grouped by cell.
    sorted: Vec<(DVec3, u32)>,
}

/// One hash slot: a cell key and its run in [`VoxelHashGrid::sorted`] (20 bytes, one cache line).
#[derive(Debug, Clone, Copy, Default)]
struct Slot {
    key: [i32; 3],
    start: u32,
    /// Points in the cell; 0 marks an empty slot.
    count: u32,
}

/// The cell of a point (callers keep `|point / radius_m|` under `i32::MAX / 2`).
#[inline]
fn cell_of(point: DVec3, radius_m: f64) -> [i32; 3] {
    let c = point / radius_m;
    [floor_i64(c.x) as i32, floor_i64(c.y) as i32, floor_i64(c.z) as i32]
}

impl VoxelHashGrid {
    /// Build over `target_m`, answering queries within `radius_m` (the max correspondence distance).
    pub fn new(target_m: &[DVec3], radius_m: f64) -> Result<Self> {
        if !(radius_m.is_finite() && radius_m > 0.0) {
            return Err(Error::InvalidInput(format!("search radius must be positive and finite, got {radius_m} m")));
        }
        if target_m.len() >= NO_NEIGHBOUR as usize {
            return Err(Error::InvalidInput(format!("{} points exceed the u32 index range", target_m.len())));
        }
        let limit = i32::MAX as f64 / 2.0;
        if let Some(i) = target_m.iter().position(|p| !p.is_finite() || (*p / radius_m).abs().max_element() > limit) {
            return Err(Error::InvalidInput(format!(
                "target point {i} is not finite or too far out: {:?}",
                target_m[i]
            )));
        }
        // (key, index) pairs are unique, so the parallel unstable sort has one possible result;
        // packed into one u64 when they fit (a cheaper sort than through the tuples).
        let cells_of: Vec<[i64; 3]> = target_m.par_iter().map(|&p| cell_of(p, radius_m).map(i64::from)).collect();
        let keyed: Vec<([i32; 3], u32)> = match KeyPacking::of_keys(&cells_of) {
            Some(packing) => sorted_packed(&packing, cells_of.par_iter().copied())
                .par_iter()
                .map(|&v| (packing.key(v).map(|c| c as i32), packing.index(v) as u32))
                .collect(),
            None => {
                let mut keyed: Vec<([i32; 3], u32)> =
                    cells_of.par_iter().enumerate().map(|(i, k)| (k.map(|c| c as i32), i as u32)).collect();
                keyed.par_sort_unstable();
                keyed
            }
        };
        let sorted = keyed.par_iter().map(|&(_, i)| (target_m[i as usize], i)).collect();
        let cells = cell_runs(&keyed);
        let mask = (table_capacity(cells.len()) - 1) as u32;
        let mut slots = vec![Slot::default(); mask as usize + 1];
        for (key, start, count) in cells {
            let slot = free_slot(key, mask, |s| slots[s as usize].count != 0);
            slots[slot as usize] = Slot { key, start, count };
        }
        Ok(Self { radius_m, mask, slots, sorted })
    }

    /// The search radius (= cell edge), metres.
    pub fn radius_m(&self) -> f64 {
        self.radius_m
    }

    /// Number of target points.
    pub fn len(&self) -> usize {
        self.sorted.len()
    }

    /// True when the grid holds no point.
    pub fn is_empty(&self) -> bool {
        self.sorted.is_empty()
    }

    /// `(start, count)` of a cell's run in the sorted arrays, when the cell is occupied.
    fn find_cell(&self, key: [i32; 3]) -> Option<(usize, usize)> {
        let mut slot = crate::geometry::voxel_hash_layout::cell_hash(key) & self.mask;
        // Linear probing ends at an empty slot; the table is at most half full, so this terminates.
        loop {
            let entry = self.slots[slot as usize];
            if entry.count == 0 {
                return None;
            }
            if entry.key == key {
                return Some((entry.start as usize, entry.count as usize));
            }
            slot = (slot + 1) & self.mask;
        }
    }

    /// Nearest target point with `|q - p|^2 <= radius^2`; ties go to the smaller target index.
    pub fn nearest(&self, query_m: DVec3) -> Option<Neighbour> {
        self.search::<false>(query_m).0
    }

    /// [`Self::nearest`] with a clearance: no target point other than the answer (no target point at
    /// all when there is none) lies closer to the query than `clearance_m`. While a query moves by
    /// `delta` and the answer's distance stays below `clearance_m - delta`, the answer is unchanged
    /// and unique (see `registration::correspondence_cache`).
    pub fn nearest_with_clearance(&self, query_m: DVec3) -> (Option<Neighbour>, f64) {
        let (hit, clear_sq_m2) = self.search::<true>(query_m);
        (hit, clear_sq_m2.max(0.0).sqrt())
    }

    /// The search; with `CLEARANCE` it also bounds from below the squared distance to every target
    /// point but the answer (scanned points exactly, skipped cells by their gap, shrunk by 1e-9).
    fn search<const CLEARANCE: bool>(&self, query_m: DVec3) -> (Option<Neighbour>, f64) {
        if !query_m.is_finite() {
            return (None, 0.0);
        }
        let limit = i32::MAX as f64 / 2.0;
        if (query_m / self.radius_m).abs().max_element() > limit {
            return (None, 0.0);
        }
        let centre = cell_of(query_m, self.radius_m);
        let radius_sq_m2 = self.radius_m * self.radius_m;
        // Query position inside its cell, in cell units: gaps to the six faces for the pruning below.
        let inside = query_m / self.radius_m - DVec3::new(centre[0] as f64, centre[1] as f64, centre[2] as f64);
        let gap_m = |d: i32, f: f64| match d {
            -1 => f * self.radius_m,
            1 => (1.0 - f) * self.radius_m,
            _ => 0.0,
        };
        let mut best_index = NO_NEIGHBOUR;
        let mut best_sq_m2 = f64::INFINITY;
        // Points beyond the 27-cell block are at least one cell edge plus the query's smallest gap to
        // its own cell's faces away.
        let mut clear_sq_m2 = if CLEARANCE {
            let margin = [inside.x, inside.y, inside.z].iter().map(|&f| f.min(1.0 - f)).fold(f64::INFINITY, f64::min);
            let beyond_m = self.radius_m * (1.0 + margin.max(0.0));
            beyond_m * beyond_m * SHRINK
        } else {
            0.0
        };
        let mut scan = |key: [i32; 3], best_index: &mut u32, best_sq_m2: &mut f64| {
            let Some((start, count)) = self.find_cell(key) else { return };
            for &(p, index) in &self.sorted[start..start + count] {
                let d_sq = (query_m - p).length_squared();
                if d_sq <= radius_sq_m2 && (d_sq < *best_sq_m2 || (d_sq == *best_sq_m2 && index < *best_index)) {
                    if CLEARANCE {
                        clear_sq_m2 = clear_sq_m2.min(*best_sq_m2);
                    }
                    *best_sq_m2 = d_sq;
                    *best_index = index;
                } else if CLEARANCE {
                    clear_sq_m2 = clear_sq_m2.min(d_sq);
                }
            }
        };
        // The query's own cell first; then only the neighbours whose box can still hold a point at
        // least as near as the best so far (or the radius). The bound is shrunk by a relative 1e-9
        // against rounding, so ties are still scanned and the answer equals the exhaustive scan's.
        scan(centre, &mut best_index, &mut best_sq_m2);
        let bound_sq = |best: f64| best.min(radius_sq_m2);
        let b = bound_sq(best_sq_m2);
        // Per axis, the offsets (-1, 0, +1) whose slab is within the bound: a face gap g counts when
        // g^2 (1 - 1e-9) <= bound; a skipped slab bounds the clearance by its gap.
        let mut skipped_sq_m2 = f64::INFINITY;
        let mut offsets = |f: f64| {
            let mut list = [0i32; 3];
            let mut n = 1;
            for d in [-1, 1] {
                let g = gap_m(d, f);
                if g * g * SHRINK <= b {
                    list[n] = d;
                    n += 1;
                } else {
                    skipped_sq_m2 = skipped_sq_m2.min(g * g * SHRINK);
                }
            }
            (list, n)
        };
        let ((ox, nx), (oy, ny), (oz, nz)) = (offsets(inside.x), offsets(inside.y), offsets(inside.z));
        for &dx in &ox[..nx] {
            for &dy in &oy[..ny] {
                for &dz in &oz[..nz] {
                    if (dx, dy, dz) == (0, 0, 0) {
                        continue;
                    }
                    let (gx, gy, gz) = (gap_m(dx, inside.x), gap_m(dy, inside.y), gap_m(dz, inside.z));
                    let box_sq_m2 = (gx * gx + gy * gy + gz * gz) * SHRINK;
                    if box_sq_m2 > bound_sq(best_sq_m2) {
                        if CLEARANCE {
                            skipped_sq_m2 = skipped_sq_m2.min(box_sq_m2);
                        }
                        continue;
                    }
                    scan([centre[0] + dx, centre[1] + dy, centre[2] + dz], &mut best_index, &mut best_sq_m2);
                }
            }
        }
        let hit = (best_index != NO_NEIGHBOUR).then_some(Neighbour { index: best_index, distance_sq_m2: best_sq_m2 });
        (hit, clear_sq_m2.min(skipped_sq_m2) * SHRINK)
    }

    /// [`Self::nearest`] for every query, in query order (rayon; each answer is independent).
    pub fn nearest_all(&self, queries_m: &[DVec3]) -> Vec<Option<Neighbour>> {
        queries_m.par_iter().map(|&q| self.nearest(q)).collect()
    }
}
