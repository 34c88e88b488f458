//! The local map's finest registration cloud, kept per map voxel: the centroid, raw point count and
//! mean normal of every finest-registration voxel, bit-identical to downsampling the whole map
//! (`registration::voxel_downsample_with_normals`) but recomputed only where the map changed.

use glam::DVec3;
use rayon::prelude::*;

use crate::geometry::key_packing::{sorted_packed, KeyPacking};
use crate::registration::{voxel_key, FinestTarget};

/// One finest-registration voxel inside a map voxel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct FineCell {
    pub key: [i64; 3],
    pub centroid_m: DVec3,
    pub count: u32,
    pub normal: Option<DVec3>,
}

/// True when voxels of `fine_m` nest in map voxels of `map_m` (`map_m = 2^k fine_m`, k >= 0): then
/// `floor(x / map_m) = floor(floor(x / fine_m) / 2^k)` exactly (a power-of-two scale commutes with
/// rounding), every fine voxel lies inside one map voxel, and its points sum in the map's order.
pub(crate) fn nests(fine_m: f64, map_m: f64) -> bool {
    let ratio = map_m / fine_m;
    (1.0..1e6).contains(&ratio) && ratio.fract() == 0.0 && (ratio as u64).is_power_of_two() && fine_m * ratio == map_m
}

/// The fine cells of one map voxel's points (insertion order) and normals: sums in input order,
/// `p * 1.0` and `n * 1.0` added as the weighted downsampling adds them, so the result is
/// bit-identical to it.
pub(crate) fn fine_cells(points_m: &[DVec3], normals: &[Option<DVec3>], fine_m: f64) -> Vec<FineCell> {
    let mut sums: Vec<([i64; 3], DVec3, u32, DVec3)> = Vec::with_capacity(8);
    for (i, &p) in points_m.iter().enumerate() {
        let key = voxel_key(p, fine_m);
        let slot = match sums.iter().position(|s| s.0 == key) {
            Some(s) => s,
            None => {
                sums.push((key, DVec3::ZERO, 0, DVec3::ZERO));
                sums.len() - 1
            }
        };
        let s = &mut sums[slot];
        s.1 += p * 1.0;
        s.2 += 1;
        if let Some(n) = normals.get(i).copied().flatten() {
            s.3 += n * 1.0;
        }
    }
    sums.into_iter()
        .map(|(key, sum, count, normal_sum)| {
            let unit = normal_sum.normalize_or_zero();
            FineCell {
                key,
                centroid_m: sum / f64::from(count),
                count,
                normal: (unit != DVec3::ZERO && unit.is_finite()).then_some(unit),
            }
        })
        .collect()
}

/// Every voxel's fine cells merged in key order (keys are unique across voxels when they nest, so
/// the sort has one result): the keys packed with each cell's position into one u64
/// ([`KeyPacking`], tight to the keys' range) and sorted, then the cells read through references
/// (no copy of the ~90-byte cells), in parallel.
pub(crate) fn merge_in_key_order<'a>(cells: impl Iterator<Item = &'a [FineCell]>) -> FinestTarget {
    let all: Vec<&FineCell> = cells.flat_map(|c| c.iter()).collect();
    let keys: Vec<[i64; 3]> = all.par_iter().map(|c| c.key).collect();
    let order: Vec<usize> = match KeyPacking::of_keys(&keys) {
        Some(packing) => {
            let sorted = sorted_packed(&packing, keys.par_iter().copied());
            sorted.par_iter().map(|&v| packing.index(v)).collect()
        }
        None => {
            let mut keyed: Vec<([i64; 3], u32)> = keys.iter().enumerate().map(|(i, &k)| (k, i as u32)).collect();
            keyed.par_sort_unstable();
            keyed.into_iter().map(|(_, i)| i as usize).collect()
        }
    };
    FinestTarget {
        points_m: order.par_iter().map(|&i| all[i].centroid_m).collect(),
        weights: order.par_iter().map(|&i| all[i].count).collect(),
        normals: order.par_iter().map(|&i| all[i].normal).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nesting_needs_a_power_of_two_ratio() {
        assert!(nests(0.5, 1.0) && nests(0.25, 1.0) && nests(1.0, 1.0));
        assert!(!nests(0.3, 1.0) && !nests(1.0, 0.5) && !nests(0.5, 1.5) && !nests(1.0 / 3.0, 1.0));
    }

    #[test]
    fn merged_cells_come_in_key_order_packed_or_wide() {
        let keys = [[3, -1, 0], [-2, 5, 7], [3, -2, 9], [-2, 5, -7], [0, 0, 0]];
        let far = [[1 << 40, 0, 0], [-(1 << 40), 1, 1]];
        for extra in [&[][..], &far[..]] {
            let all: Vec<[i64; 3]> = keys.iter().chain(extra).copied().collect();
            let mut sorted = all.clone();
            sorted.sort_unstable();
            // Each cell's count is its rank in key order, so the merged counts read 1, 2, 3...
            let cells: Vec<FineCell> = all
                .iter()
                .map(|&key| {
                    let rank = sorted.iter().position(|k| *k == key).unwrap_or(0) as u32;
                    FineCell { key, centroid_m: DVec3::splat(f64::from(rank)), count: rank + 1, normal: None }
                })
                .collect();
            let (a, b) = cells.split_at(2);
            let t = merge_in_key_order([a, b].into_iter());
            assert_eq!(t.weights, (1..=all.len() as u32).collect::<Vec<_>>(), "far keys: {}", !extra.is_empty());
            assert_eq!(t.points_m[1], DVec3::splat(1.0));
        }
    }
}
