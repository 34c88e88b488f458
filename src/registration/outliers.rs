//! Statistical outlier removal: drop points whose mean distance to their k neighbours is far above
//! the cloud's average.

use glam::DVec3;

use super::normals::k_nearest_all;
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
    if points_m.len() <= config.k_neighbours + 1 || config.k_neighbours == 0 {
        return Ok(points_m.to_vec());
    }
    let neighbours = k_nearest_all(points_m, config.k_neighbours + 1)?;
    let mean_distance_m: Vec<f64> = points_m
        .iter()
        .zip(&neighbours)
        .map(|(&p, idx)| {
            let others = idx.iter().skip(1);
            others.map(|&i| (points_m[i as usize] - p).length()).sum::<f64>() / config.k_neighbours as f64
        })
        .collect();
    // Sequential sums: the threshold is identical whatever the thread count.
    let n = mean_distance_m.len() as f64;
    let mean = mean_distance_m.iter().sum::<f64>() / n;
    let std = (mean_distance_m.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / n).sqrt();
    let threshold_m = mean + config.std_ratio * std;
    Ok(points_m.iter().zip(&mean_distance_m).filter(|(_, &d)| d <= threshold_m).map(|(&p, _)| p).collect())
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
}
