//! The voxel-hash layout shared by the CPU grid (registration), the `nn_voxel_hash` / `icp_reduce`
//! WGSL kernels and their CPU twins: cell keys, the spatial hash, runs of sorted cells and the flat
//! f32 tables uploaded to the device.

use bytemuck::{Pod, Zeroable};
use glam::DVec3;

use crate::{Error, Result};

/// Sentinel of "no neighbour" (`u32::MAX`); an empty hash slot has `count == 0`.
pub const NO_NEIGHBOUR: u32 = u32::MAX;

/// The squared distance written with "no neighbour" (NO_NEIGHBOUR_DISTANCE_SQ_M2 in
/// shaders/shared/voxel_hash_search.wgsl).
pub const NO_NEIGHBOUR_DISTANCE_SQ_M2: f32 = 3.4e38;

/// The nearest target point to a query, when one lies within the grid's radius.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Neighbour {
    /// Index into the target cloud as given to the builder.
    pub index: u32,
    /// Squared distance from the query, square metres.
    pub distance_sq_m2: f64,
}

/// `floor(x)` as an integer for `|x| < 2^62`: a truncating cast and one correction (the baseline
/// x86-64 target has no rounding instruction, so `f64::floor` is a libm call).
#[inline]
pub fn floor_i64(x: f64) -> i64 {
    let t = x as i64;
    t - i64::from((t as f64) > x)
}

/// Spatial hash of a cell key (Teschner et al. 2003, "Optimized Spatial Hashing", eq. 1).
pub fn cell_hash(key: [i32; 3]) -> u32 {
    (key[0] as u32).wrapping_mul(73_856_093)
        ^ (key[1] as u32).wrapping_mul(19_349_663)
        ^ (key[2] as u32).wrapping_mul(83_492_791)
}

/// Runs of equal cell keys in `(key, index)` pairs sorted by key: `(key, first position, count)`.
/// Shared by the CPU grid and the GPU tables, so both lay cells out identically.
pub fn cell_runs(keyed: &[([i32; 3], u32)]) -> Vec<([i32; 3], u32, u32)> {
    let mut cells: Vec<([i32; 3], u32, u32)> = Vec::new();
    for (pos, &(key, _)) in keyed.iter().enumerate() {
        match cells.last_mut() {
            Some(last) if last.0 == key => last.2 += 1,
            _ => cells.push((key, pos as u32, 1)),
        }
    }
    cells
}

/// Slots of the open-addressing table for `cells` occupied cells: twice their count, a power of
/// two, at least 16 (at most half full, so linear probing always ends at an empty slot).
pub fn table_capacity(cells: usize) -> usize {
    (2 * cells).max(16).next_power_of_two()
}

/// The first free slot for `key` by linear probing from its hash (`mask` = capacity - 1).
pub fn free_slot(key: [i32; 3], mask: u32, occupied: impl Fn(u32) -> bool) -> u32 {
    let mut slot = cell_hash(key) & mask;
    while occupied(slot) {
        slot = (slot + 1) & mask;
    }
    slot
}

/// Uniform parameters of the GPU search. Keep in sync with shaders/shared/voxel_hash_search.wgsl
/// (NnParams).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct NnParams {
    /// `1 / cell edge` (cell edge = search radius), per metre.
    pub inv_cell_per_m: f32,
    /// Squared search radius, square metres.
    pub radius_sq_m2: f32,
    /// Hash table capacity - 1 (capacity a power of two).
    pub mask: u32,
    /// Queries in this dispatch.
    pub query_count: u32,
}
const _: () = assert!(std::mem::size_of::<NnParams>() == 16);

/// One hash slot. Keep in sync with shaders/shared/voxel_hash_search.wgsl (NnSlot); `count == 0` = empty.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Pod, Zeroable)]
pub struct NnSlot {
    pub kx: i32,
    pub ky: i32,
    pub kz: i32,
    /// First sorted point of the cell.
    pub start: u32,
    /// Points in the cell.
    pub count: u32,
}
const _: () = assert!(std::mem::size_of::<NnSlot>() == 20);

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
    /// Build the tables over `target_m` around `origin_m` for queries within `radius_m`.
    pub fn build(target_m: &[DVec3], origin_m: DVec3, radius_m: f64) -> Result<Self> {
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
                return Err(Error::InvalidInput(format!(
                    "target point {i} is not finite or over 1e6 m from the origin"
                )));
            }
            local.push([q[0], q[1], q[2], 0.0]);
        }
        let inv_cell_per_m = (1.0 / radius_m) as f32;
        let mut keyed: Vec<([i32; 3], u32)> =
            local.iter().enumerate().map(|(i, &p)| (cell_of_local(p, inv_cell_per_m), i as u32)).collect();
        keyed.sort_unstable();
        let points_local = keyed.iter().map(|&(_, i)| local[i as usize]).collect();
        let indices = keyed.iter().map(|&(_, i)| i).collect();
        let cells = cell_runs(&keyed);
        let mask = (table_capacity(cells.len()) - 1) as u32;
        let mut slots = vec![NnSlot { kx: 0, ky: 0, kz: 0, start: 0, count: 0 }; mask as usize + 1];
        for (key, start, count) in cells {
            let slot = free_slot(key, mask, |s| slots[s as usize].count != 0);
            slots[slot as usize] = NnSlot { kx: key[0], ky: key[1], kz: key[2], start, count };
        }
        let radius_sq_m2 = (radius_m as f32) * (radius_m as f32);
        let params = NnParams { inv_cell_per_m, radius_sq_m2, mask, query_count: 0 };
        Ok(Self { origin_m, params, slots, points_local, indices })
    }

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
pub fn cell_of_local(p: [f32; 4], inv_cell_per_m: f32) -> [i32; 3] {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floor_i64_matches_floor() {
        for x in [-2.5, -2.0, -1e-300, -0.0, 0.0, 0.3, 1.0, 7.999_999_999, -7.999_999_999, 1e15 + 0.5, -1e15 - 0.5] {
            assert_eq!(floor_i64(x), x.floor() as i64, "{x}");
        }
    }
}
