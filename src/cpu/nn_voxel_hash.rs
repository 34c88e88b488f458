//! CPU twin of `nn_voxel_hash.wgsl` and its `shared/voxel_hash_search.wgsl` (same loops, same f32 arithmetic), and the host-side builder of
//! the tables both read.

use glam::DVec3;
use rayon::prelude::*;

use crate::kernels::nn_voxel_hash::{NnHit, NnParams, NnSlot, NO_NEIGHBOUR_DISTANCE_SQ_M2};
use crate::registration::voxel_hash::{cell_hash, NO_NEIGHBOUR};
use crate::{Error, Result};

/// The flat tables of a target cloud, in local-origin f32 metres, as uploaded to the GPU.
#[derive(Debug, Clone, PartialEq)]
pub struct NnVoxelHashTables {
    /// Local origin (f64, mapping frame) subtracted from every point and query.
    pub origin_m: DVec3,
    /// Uniform parameters; `query_count` is set per dispatch.
    pub params: NnParams,
    /// Open-addressing hash table of occupied cells.
    pub slots: Vec<NnSlot>,
    /// Target points sorted by cell, local metres (w = 0).
    pub points_local: Vec<[f32; 4]>,
    /// Original index of each sorted point.
    pub indices: Vec<u32>,
}

impl NnVoxelHashTables {
    /// The target's per-point `normals` (original order) in sorted order, as `icp_reduce` reads them:
    /// xyz and w = 1, or all zero where a point has none. `normals` covers every target point.
    pub fn normals_sorted(&self, normals: &[Option<DVec3>]) -> Vec<[f32; 4]> {
        self.indices
            .iter()
            .map(|&i| match normals[i as usize] {
                Some(n) => [n.x as f32, n.y as f32, n.z as f32, 1.0],
                None => [0.0; 4],
            })
            .collect()
    }
}

/// f32 cell of a local point: `floor(p * inv_cell)` per axis, as the kernel computes it.
fn cell_of(p: [f32; 4], inv_cell_per_m: f32) -> [i32; 3] {
    [
        (p[0] * inv_cell_per_m).floor() as i32,
        (p[1] * inv_cell_per_m).floor() as i32,
        (p[2] * inv_cell_per_m).floor() as i32,
    ]
}

/// A local-origin f32 query (w = 1), or a skipped one (w = 0) when non-finite or out of range.
pub fn local_query(point_m: DVec3, origin_m: DVec3) -> [f32; 4] {
    let l = point_m - origin_m;
    // Keep |p / cell| far from i32 overflow; 1e6 m covers any scan.
    if l.is_finite() && l.abs().max_element() < 1e6 {
        [l.x as f32, l.y as f32, l.z as f32, 1.0]
    } else {
        [0.0; 4]
    }
}

/// Build the tables over `target_m` around `origin_m` for queries within `radius_m`.
pub fn build_tables(target_m: &[DVec3], origin_m: DVec3, radius_m: f64) -> Result<NnVoxelHashTables> {
    if !(radius_m.is_finite() && radius_m > 1e-6) {
        return Err(Error::InvalidInput(format!("search radius must be positive and finite, got {radius_m} m")));
    }
    if target_m.len() >= NO_NEIGHBOUR as usize {
        return Err(Error::InvalidInput(format!("{} points exceed the u32 index range", target_m.len())));
    }
    let mut local = Vec::with_capacity(target_m.len());
    for (i, &p) in target_m.iter().enumerate() {
        let q = local_query(p, origin_m);
        if q[3] != 1.0 {
            return Err(Error::InvalidInput(format!("target point {i} is not finite or over 1e6 m from the origin")));
        }
        local.push([q[0], q[1], q[2], 0.0]);
    }
    let inv_cell_per_m = (1.0 / radius_m) as f32;
    let mut keyed: Vec<([i32; 3], u32)> =
        local.iter().enumerate().map(|(i, &p)| (cell_of(p, inv_cell_per_m), i as u32)).collect();
    keyed.sort_unstable();
    let points_local = keyed.iter().map(|&(_, i)| local[i as usize]).collect();
    let indices = keyed.iter().map(|&(_, i)| i).collect();
    let cells = crate::registration::voxel_hash::cell_runs(&keyed);
    let capacity = (2 * cells.len()).max(16).next_power_of_two();
    let mask = (capacity - 1) as u32;
    let mut slots = vec![NnSlot { kx: 0, ky: 0, kz: 0, start: 0, count: 0 }; capacity];
    for (key, start, count) in cells {
        let mut slot = cell_hash(key) & mask;
        while slots[slot as usize].count != 0 {
            slot = (slot + 1) & mask;
        }
        slots[slot as usize] = NnSlot { kx: key[0], ky: key[1], kz: key[2], start, count };
    }
    let radius_sq_m2 = (radius_m as f32) * (radius_m as f32);
    let params = NnParams { inv_cell_per_m, radius_sq_m2, mask, query_count: 0 };
    Ok(NnVoxelHashTables { origin_m, params, slots, points_local, indices })
}

/// The nearest target of `shaders/shared/voxel_hash_search.wgsl` (`nearest_target`): original index,
/// position in the sorted tables and f32 squared distance, or None beyond the radius. The caller keeps
/// the query finite and far from the i32 cell range.
pub fn nearest_sorted(t: &NnVoxelHashTables, q: [f32; 3]) -> Option<(u32, u32, f32)> {
    let p = &t.params;
    let mut best_index = NO_NEIGHBOUR;
    let mut best_sorted = NO_NEIGHBOUR;
    let mut best_sq = NO_NEIGHBOUR_DISTANCE_SQ_M2;
    let centre = cell_of([q[0], q[1], q[2], 0.0], p.inv_cell_per_m);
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
