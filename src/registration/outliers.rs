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
pub(crate) struct CleanedWithNormals {
    /// Input indices of the kept points, ascending.
    pub kept_indices: Vec<u32>,
    /// The kept points' normals, in the same order.
    pub normals: Vec<Option<DVec3>>,
}

/// [`remove_statistical_outliers`] followed by [`super::estimate_normals`] of the kept points, sharing
/// one kd-tree: a kept point whose neighbour list lost no point has the same neighbours among the
/// kept ones; the others take the kept prefix of a longer list from the same tree.
pub(crate) fn remove_outliers_with_normals(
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn isolated_points_are_removed_and_order_kept() {
        let mut pts: Vec<DVec3> =
            (0..400).map(|i| DVec3::new((i % 20) as f64 * 0.1, (i / 20) as f64 * 0.1, 0.0)).collect();
        pts.insert(37, DVec3::new(50.0, 0.0, 0.0));
        pts.push(DVec3::new(0.0, -40.0, 9.0));
        let kept = remove_statistical_outliers(&pts, &OutlierConfig::default()).unwrap_or_default();
        assert_eq!(kept.len(), 400);
        assert!(kept.iter().all(|p| p.length() < 10.0));
        assert_eq!(kept[37], DVec3::new(17.0 * 0.1, 0.1, 0.0), "input order kept");
    }

    #[test]
    fn shared_pass_normals_equal_normals_of_the_kept_points() {
        // A wavy surface and a strict threshold, so many removed points sit in kept points' lists.
        let pts: Vec<DVec3> = (0..900)
            .map(|i| {
                let (u, v) = (f64::from(i % 30) * 0.2, f64::from(i / 30) * 0.2);
                let lift = if i % 7 == 0 { 0.15 } else { 0.0 };
                DVec3::new(u, v, (u * 0.7).sin() * 0.3 + (v * 0.4).cos() * 0.2 + lift)
            })
            .collect();
        let outliers = OutlierConfig { k_neighbours: 8, std_ratio: 0.3 };
        let normal_config = NormalConfig { sensor_origin_m: DVec3::new(3.0, 3.0, 10.0), ..NormalConfig::default() };
        let cleaned = remove_outliers_with_normals(&pts, &outliers, &normal_config).unwrap_or_default();
        let kept: Vec<DVec3> = cleaned.kept_indices.iter().map(|&i| pts[i as usize]).collect();
        assert_eq!(kept, remove_statistical_outliers(&pts, &outliers).unwrap_or_default());
        assert!(kept.len() < 850 && kept.len() > 300, "{} kept", kept.len());
        let direct = super::super::estimate_normals(&kept, &normal_config).unwrap_or_default();
        assert_eq!(direct.len(), cleaned.normals.len());
        for (i, (a, b)) in cleaned.normals.iter().zip(&direct).enumerate() {
            match (a, b) {
                (Some(a), Some(b)) => assert!((*a - *b).length() < 1e-9, "point {i}: {a:?} vs {b:?}"),
                (None, None) => {}
                _ => panic!("point {i}: {a:?} vs {b:?}"),
            }
        }
    }
}
