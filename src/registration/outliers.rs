//! Statistical outlier removal: drop points whose mean distance to their k neighbours is far above
//! the cloud's average.

use glam::DVec3;

use super::normals::{k_nearest_all, normals_from_neighbour_lists, NeighbourIndex, NormalConfig};
use crate::Result;

/// Options of [`remove_statistical_outliers`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutlierConfig {
    /// Neighbours per point, the point itself excluded.
    pub k_neighbours: usize,
    /// Keep a point when its mean neighbour distance `d_i <= mean(d) + std_ratio * std(d)`.
    pub std_ratio: f64,
}

impl Default for OutlierConfig {
    fn default() -> Self {
        Self { k_neighbours: 8, std_ratio: 3.0 }
    }
}

/// The points that pass the statistical test, in input order.
pub fn remove_statistical_outliers(points_m: &[DVec3], config: &OutlierConfig) -> Result<Vec<DVec3>> {
    Ok(statistical_inliers(points_m, config)?.into_iter().map(|i| points_m[i as usize]).collect())
}

/// Indices of the points that pass the statistical test, ascending.
pub(crate) fn statistical_inliers(points_m: &[DVec3], config: &OutlierConfig) -> Result<Vec<u32>> {
    if points_m.len() <= config.k_neighbours + 1 || config.k_neighbours == 0 {
        return Ok((0..points_m.len() as u32).collect());
    }
    let neighbours = k_nearest_all(points_m, config.k_neighbours + 1)?;
    let keep = inlier_mask(points_m, &neighbours, config);
    Ok(keep.iter().enumerate().filter(|(_, &k)| k).map(|(i, _)| i as u32).collect())
}

/// Per point, whether it passes the test, from its neighbour lists (itself first, at least
/// `k_neighbours + 1` long; any further entries are ignored).
pub(crate) fn inlier_mask(points_m: &[DVec3], neighbours: &[Vec<u32>], config: &OutlierConfig) -> Vec<bool> {
    let mean_distance_m: Vec<f64> = points_m
        .iter()
        .zip(neighbours)
        .map(|(&p, idx)| {
            let others = idx.iter().skip(1).take(config.k_neighbours);
            others.map(|&i| (points_m[i as usize] - p).length()).sum::<f64>() / config.k_neighbours as f64
        })
        .collect();
    // Sequential sums: the threshold is identical whatever the thread count.
    let n = mean_distance_m.len() as f64;
    let mean = mean_distance_m.iter().sum::<f64>() / n;
    let std = (mean_distance_m.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / n).sqrt();
    let threshold_m = mean + config.std_ratio * std;
    mean_distance_m.iter().map(|&d| d <= threshold_m).collect()
}

/// A cloud cleaned of outliers, with the normals of the kept points.
#[derive(Debug, Clone, Default)]
pub struct CleanedWithNormals {
    /// Input indices of the kept points, ascending.
    pub kept_indices: Vec<u32>,
    /// The kept points' normals, in the same order.
    pub normals: Vec<Option<DVec3>>,
}

/// [`remove_statistical_outliers`] followed by [`super::estimate_normals`] of the kept points, sharing
/// one kd-tree: a kept point whose neighbour list lost no point has the same neighbours among the
/// kept ones; the others take the kept prefix of a longer list from the same tree.
pub fn remove_outliers_with_normals(
    points_m: &[DVec3],
    outliers: &OutlierConfig,
    normals: &NormalConfig,
) -> Result<CleanedWithNormals> {
    let k = (outliers.k_neighbours + 1).max(normals.k_neighbours);
    if points_m.len() <= k || outliers.k_neighbours == 0 || normals.k_neighbours < 3 {
        let kept_indices = statistical_inliers(points_m, outliers)?;
        let kept: Vec<DVec3> = kept_indices.iter().map(|&i| points_m[i as usize]).collect();
        let n = super::estimate_normals(&kept, normals)?;
        return Ok(CleanedWithNormals { kept_indices, normals: n });
    }
    let index = NeighbourIndex::new(points_m)?;
    let neighbours = index.all(k)?;
    let keep = inlier_mask(points_m, &neighbours, outliers);
    let mut new_index = vec![u32::MAX; points_m.len()];
    let mut kept = Vec::new();
    let mut kept_indices = Vec::new();
    for (i, (&p, _)) in points_m.iter().zip(&keep).enumerate().filter(|(_, (_, &k))| k) {
        new_index[i] = kept.len() as u32;
        kept.push(p);
        kept_indices.push(i as u32);
    }
    let mut lists: Vec<Vec<u32>> = Vec::with_capacity(kept.len());
    let mut stale = Vec::new();
    for (i, idx) in neighbours.iter().enumerate().filter(|(i, _)| keep[*i]) {
        let idx = &idx[..normals.k_neighbours];
        if idx.iter().all(|&j| keep[j as usize]) {
            lists.push(idx.iter().map(|&j| new_index[j as usize]).collect());
        } else {
            stale.push((lists.len(), points_m[i]));
            lists.push(Vec::new());
        }
    }
    if !stale.is_empty() {
        // The kept prefix of longer lists from the same tree (no second tree over the kept points).
        let queries: Vec<DVec3> = stale.iter().map(|&(_, p)| p).collect();
        for ((slot, _), list) in stale.iter().zip(index.kept_of(&queries, normals.k_neighbours, &keep)?) {
            lists[*slot] = list.iter().map(|&j| new_index[j as usize]).collect();
        }
    }
    let n = normals_from_neighbour_lists(&kept, &lists, normals);
    Ok(CleanedWithNormals { kept_indices, normals: n })
}
