//! Voxel-grid downsampling: one centroid per occupied voxel, in a deterministic (sorted key) order.

use glam::DVec3;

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
    let mut keyed: Vec<([i64; 3], u32)> =
        points_m.iter().enumerate().map(|(i, &p)| (voxel_key(p, voxel_m), i as u32)).collect();
    // Sorting (key, index) pairs: equal keys keep input order, so sums below are order-fixed.
    keyed.sort_unstable();
    let mut out = Vec::new();
    let mut start = 0;
    while start < keyed.len() {
        let key = keyed[start].0;
        let mut end = start;
        let mut sum = DVec3::ZERO;
        while end < keyed.len() && keyed[end].0 == key {
            sum += points_m[keyed[end].1 as usize];
            end += 1;
        }
        out.push(sum / (end - start) as f64);
        start = end;
    }
    Ok(out)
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
}
