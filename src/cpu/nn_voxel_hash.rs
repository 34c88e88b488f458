//! CPU twin of `nn_voxel_hash.wgsl` and its `shared/voxel_hash_search.wgsl` (same loops, same f32
//! arithmetic) over the tables of `geometry::voxel_hash_layout`.

use rayon::prelude::*;

use crate::geometry::voxel_hash_layout::{
    cell_hash, cell_of_local, NnVoxelHashTables, NO_NEIGHBOUR, NO_NEIGHBOUR_DISTANCE_SQ_M2,
};
use crate::kernels::nn_voxel_hash::NnHit;

/// The nearest target of `shaders/shared/voxel_hash_search.wgsl` (`nearest_target`): original index,
/// position in the sorted tables and f32 squared distance, or None beyond the radius. The caller keeps
/// the query finite and far from the i32 cell range.
pub fn nearest_sorted(t: &NnVoxelHashTables, q: [f32; 3]) -> Option<(u32, u32, f32)> {
    let p = &t.params;
    let mut best_index = NO_NEIGHBOUR;
    let mut best_sorted = NO_NEIGHBOUR;
    let mut best_sq = NO_NEIGHBOUR_DISTANCE_SQ_M2;
    let centre = cell_of_local([q[0], q[1], q[2], 0.0], p.inv_cell_per_m);
    for dx in -1..=1 {
        for dy in -1..=1 {
            for dz in -1..=1 {
                let key = [centre[0].wrapping_add(dx), centre[1].wrapping_add(dy), centre[2].wrapping_add(dz)];
                let mut slot = cell_hash(key) & p.mask;
                for _probe in 0..=p.mask {
                    let e = t.slots[slot as usize];
                    if e.count == 0 {
                        break;
                    }
                    if [e.kx, e.ky, e.kz] == key {
                        for k in e.start..e.start + e.count {
                            let s = t.points_local[k as usize];
                            let (dx, dy, dz) = (q[0] - s[0], q[1] - s[1], q[2] - s[2]);
                            let d_sq = dx * dx + dy * dy + dz * dz;
                            let index = t.indices[k as usize];
                            if d_sq <= p.radius_sq_m2 && (d_sq < best_sq || (d_sq == best_sq && index < best_index)) {
                                best_sq = d_sq;
                                best_index = index;
                                best_sorted = k;
                            }
                        }
                        break;
                    }
                    slot = (slot + 1) & p.mask;
                }
            }
        }
    }
    (best_index != NO_NEIGHBOUR).then_some((best_index, best_sorted, best_sq))
}

/// The kernel's body for one query.
fn query_one(t: &NnVoxelHashTables, q: [f32; 4]) -> NnHit {
    let nearest = if q[3] == 1.0 { nearest_sorted(t, [q[0], q[1], q[2]]) } else { None };
    match nearest {
        Some((index, _, distance_sq_m2)) => NnHit { index, distance_sq_m2 },
        None => NnHit { index: NO_NEIGHBOUR, distance_sq_m2: NO_NEIGHBOUR_DISTANCE_SQ_M2 },
    }
}

/// One hit per query (local f32, see [`local_query`]), in query order.
pub fn nn_voxel_hash(tables: &NnVoxelHashTables, queries_local: &[[f32; 4]]) -> Vec<NnHit> {
    queries_local.par_iter().map(|&q| query_one(tables, q)).collect()
}
