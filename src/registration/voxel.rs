//! Voxel-grid downsampling: one centroid per occupied voxel, in a deterministic (sorted key) order.

use foldhash::fast::FixedState;
use glam::DVec3;
use hashbrown::HashMap;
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
    Ok(voxel_downsample_weighted(points_m, None, voxel_m)?.0)
}

/// [`voxel_downsample`] of points that each stand for `weights[i]` raw points (None = 1 each):
/// weighted centroids and the summed weight per voxel. Downsampling an already downsampled cloud
/// with its counts gives the centroid of the raw points of the fine voxels in each coarse voxel
/// (exactly the raw centroid where the fine voxels nest in the coarse ones).
pub fn voxel_downsample_weighted(
    points_m: &[DVec3],
    weights: Option<&[u32]>,
    voxel_m: f64,
) -> Result<(Vec<DVec3>, Vec<u32>)> {
    if weights.is_some_and(|w| w.len() != points_m.len()) {
        return Err(Error::InvalidInput(format!(
            "{} weights for {} points",
            weights.map_or(0, <[u32]>::len),
            points_m.len()
        )));
    }
    if !(voxel_m.is_finite() && voxel_m > 0.0) {
        return Err(Error::InvalidInput(format!("voxel size must be positive and finite, got {voxel_m} m")));
    }
    if let Some(i) = points_m.iter().position(|p| !p.is_finite()) {
        return Err(Error::InvalidInput(format!("point {i} is not finite: {:?}", points_m[i])));
    }
    // Keys relative to the first point's voxel, packed into a u64 (21 bits per axis, biased positive,
    // so the packed order is the (ix, iy, iz) order) when every offset fits: a cheaper hash key.
    let Some(&first) = points_m.first() else { return Ok((Vec::new(), Vec::new())) };
    let origin = voxel_key(first, voxel_m);
    // floor(x / v) is monotonic, so the keys of the bounding box corners bound every key.
    let (lo, hi) = points_m.iter().fold((first, first), |(a, b), &p| (a.min(p), b.max(p)));
    let (key_lo, key_hi) = (voxel_key(lo, voxel_m), voxel_key(hi, voxel_m));
    let fits = (0..3).all(|a| {
        let reach =
            key_lo[a].saturating_sub(origin[a]).unsigned_abs().max(key_hi[a].saturating_sub(origin[a]).unsigned_abs());
        reach < PACK_BIAS as u64
    });
    if fits {
        let pack = |p: DVec3| {
            let k = voxel_key(p, voxel_m);
            let o = [0, 1, 2].map(|a| (k[a] - origin[a] + PACK_BIAS) as u64);
            o[0] << (2 * PACK_BITS) | o[1] << PACK_BITS | o[2]
        };
        Ok(centroids_by_key(points_m, weights, pack))
    } else {
        Ok(centroids_by_key(points_m, weights, |p| voxel_key(p, voxel_m)))
    }
}

/// Bits per axis of a packed key, and the bias that makes a signed offset non-negative.
const PACK_BITS: u32 = 21;
const PACK_BIAS: i64 = 1 << (PACK_BITS - 1);

/// One pass accumulating (sum, count) per key in input order, then the occupied voxels in key
/// order: the same sums as a sort by (key, index), in O(n + m log m) for m voxels.
/// A weight of 1 adds `p * 1.0 = p`: the unweighted sums are bit-identical to plain sums.
fn centroids_by_key<K: Ord + Copy + Send + std::hash::Hash>(
    points_m: &[DVec3],
    weights: Option<&[u32]>,
    key: impl Fn(DVec3) -> K,
) -> (Vec<DVec3>, Vec<u32>) {
    let mut sums: HashMap<K, (DVec3, u32), FixedState> =
        HashMap::with_capacity_and_hasher(points_m.len() / 4 + 16, FixedState::default());
    for (i, &p) in points_m.iter().enumerate() {
        let w = weights.map_or(1, |w| w[i]);
        let cell = sums.entry(key(p)).or_insert((DVec3::ZERO, 0));
        cell.0 += p * f64::from(w);
        cell.1 += w;
    }
    let mut voxels: Vec<(K, DVec3, u32)> = sums.into_iter().map(|(k, (s, n))| (k, s, n)).collect();
    voxels.par_sort_unstable_by_key(|v| v.0);
    voxels.into_iter().filter(|v| v.2 > 0).map(|(_, sum, n)| (sum / f64::from(n), n)).unzip()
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
    fn weighted_downsampling_of_nested_voxels_is_the_raw_centroid() {
        // 0.5 m voxels nest in 1 m ones: the weighted coarse centroids equal the raw ones.
        let pts: Vec<DVec3> = (0..500)
            .map(|i| DVec3::new(f64::from(i % 17) * 0.13, f64::from(i % 23) * 0.11, f64::from(i % 7) * 0.3))
            .collect();
        let (fine, counts) = voxel_downsample_weighted(&pts, None, 0.5).unwrap_or_default();
        assert_eq!(counts.iter().sum::<u32>(), 500);
        let (coarse, coarse_counts) = voxel_downsample_weighted(&fine, Some(&counts), 1.0).unwrap_or_default();
        let direct = voxel_downsample(&pts, 1.0).unwrap_or_default();
        assert_eq!(coarse.len(), direct.len());
        assert_eq!(coarse_counts.iter().sum::<u32>(), 500);
        for (a, b) in coarse.iter().zip(&direct) {
            assert!((*a - *b).length() < 1e-12, "{a:?} vs {b:?}");
        }
        assert!(voxel_downsample_weighted(&pts, Some(&[1, 2]), 1.0).is_err());
    }

    #[test]
    fn packed_and_wide_keys_give_the_same_centroids() {
        // Offsets beyond 2^20 voxels from the first point take the unpacked path; the order must
        // be the (ix, iy, iz) order either way.
        let near = [DVec3::new(0.5, -3.5, 2.5), DVec3::new(-7.5, 0.5, 0.5), DVec3::new(0.6, -3.4, 2.4)];
        let out = voxel_downsample(&near, 1.0).unwrap_or_default();
        assert_eq!(out, vec![DVec3::new(-7.5, 0.5, 0.5), (near[0] + near[2]) / 2.0]);
        let mut wide = near.to_vec();
        wide.push(DVec3::new(3.0e6, 0.0, 0.0));
        let out = voxel_downsample(&wide, 1.0).unwrap_or_default();
        assert_eq!(out, vec![DVec3::new(-7.5, 0.5, 0.5), (near[0] + near[2]) / 2.0, DVec3::new(3.0e6, 0.0, 0.0)]);
    }
}
