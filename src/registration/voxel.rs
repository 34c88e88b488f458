//! Voxel-grid downsampling: one centroid per occupied voxel, in a deterministic (sorted key) order.

use glam::DVec3;
use rayon::prelude::*;

use crate::{Error, Result};

/// Integer voxel coordinates of a point: `floor(p / voxel_m)` per axis.
pub fn voxel_key(point: DVec3, voxel_m: f64) -> [i64; 3] {
    let c = (point / voxel_m).floor();
    [c.x as i64, c.y as i64, c.z as i64]
}

/// Replace the points of every occupied voxel of edge `voxel_m` by their centroid.
///
/// Output order: voxels sorted by key `(ix, iy, iz)`; within a voxel the sum runs in input order, so
/// the result is bit-identical whatever the thread count. Non-finite points are an error.
pub fn voxel_downsample(points_m: &[DVec3], voxel_m: f64) -> Result<Vec<DVec3>> {
    if !(voxel_m.is_finite() && voxel_m > 0.0) {
        return Err(Error::InvalidInput(format!("voxel size must be positive and finite, got {voxel_m} m")));
    }
    if let Some(i) = points_m.iter().position(|p| !p.is_finite()) {
        return Err(Error::InvalidInput(format!("point {i} is not finite: {:?}", points_m[i])));
    }
    let keys: Vec<[i64; 3]> = points_m.par_iter().map(|&p| voxel_key(p, voxel_m)).collect();
    let order = sorted_by_key(&keys);
    let mut out = Vec::new();
    let mut start = 0;
    while start < order.len() {
        let key = keys[order[start] as usize];
        let mut end = start;
        let mut sum = DVec3::ZERO;
        while end < order.len() && keys[order[end] as usize] == key {
            sum += points_m[order[end] as usize];
            end += 1;
        }
        out.push(sum / (end - start) as f64);
        start = end;
    }
    Ok(out)
}

/// Point indices sorted by `(key, index)`: equal keys keep input order, so sums over a voxel are
/// order-fixed, and the pairs are unique, so the parallel unstable sort has one possible result.
fn sorted_by_key(keys: &[[i64; 3]]) -> Vec<u32> {
    const BITS: u32 = 21;
    let lo = keys.iter().fold([i64::MAX; 3], |m, k| [m[0].min(k[0]), m[1].min(k[1]), m[2].min(k[2])]);
    let hi = keys.iter().fold([i64::MIN; 3], |m, k| [m[0].max(k[0]), m[1].max(k[1]), m[2].max(k[2])]);
    let fits = (0..3).all(|a| hi[a].checked_sub(lo[a]).is_some_and(|span| span < 1 << BITS));
    if fits {
        // Offsets packed x | y | z into 63 bits keep the lexicographic key order; the index breaks ties.
        let pack = |k: &[i64; 3]| {
            let o = |a: usize| (k[a] - lo[a]) as u64;
            (o(0) << (2 * BITS) | o(1) << BITS | o(2)) as u128
        };
        let mut packed: Vec<u128> = keys.par_iter().enumerate().map(|(i, k)| pack(k) << 32 | i as u128).collect();
        packed.par_sort_unstable();
        packed.into_par_iter().map(|v| v as u32).collect()
    } else {
        let mut keyed: Vec<([i64; 3], u32)> = keys.par_iter().enumerate().map(|(i, &k)| (k, i as u32)).collect();
        keyed.par_sort_unstable();
        keyed.into_par_iter().map(|(_, i)| i).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn centroids_in_key_order() {
        let pts = [DVec3::new(0.1, 0.1, 0.1), DVec3::new(1.5, 0.0, 0.0), DVec3::new(0.3, 0.3, 0.3)];
        let out = voxel_downsample(&pts, 1.0).unwrap_or_default();
        assert_eq!(out.len(), 2);
        assert!((out[0] - DVec3::splat(0.2)).length() < 1e-12);
        assert!((out[1] - DVec3::new(1.5, 0.0, 0.0)).length() < 1e-12);
    }

    #[test]
    fn packed_and_wide_key_orders_agree() {
        let keys = [[3, -1, 0], [-2, 5, 5], [3, -1, 0], [-2, 4, 9], [0, 0, 0]];
        assert_eq!(sorted_by_key(&keys), vec![3, 1, 4, 0, 2]);
        let wide = [[3, -1, 0], [-2, 5, 5], [3, -1, 0], [-2, 4, 9], [1 << 40, 0, 0]];
        assert_eq!(sorted_by_key(&wide), vec![3, 1, 0, 2, 4]);
    }
}
