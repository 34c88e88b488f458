//! Normals from the k nearest neighbours (PCA: the covariance's smallest eigenvector), oriented
//! towards the sensor, plus the shared k-NN helper.

use std::num::NonZero;

use glam::DVec3;
use kiddo::{Eytzinger, KdTree, SquaredEuclidean, VecOfArenas};
use rayon::prelude::*;

use crate::geometry::linalg::smallest_eigenvector;
use crate::{Error, Result};

/// kiddo's immutable tree with 16-point leaves (its default is 32): 7 % less CPU for the k = 10
/// queries of normal estimation on a voxel-downsampled KITTI scan.
type NeighbourTree = KdTree<f64, u32, Eytzinger, VecOfArenas<f64, u32, 3, LEAF_POINTS>, 3, LEAF_POINTS>;
const LEAF_POINTS: usize = 16;

/// Options of [`estimate_normals`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NormalConfig {
    /// Neighbours per point, the point itself included.
    pub k_neighbours: usize,
    /// Sensor position in the cloud's frame, metres; normals are flipped to face it.
    pub sensor_origin_m: DVec3,
    /// A normal is invalid when `lambda_mid < min_planarity_ratio * lambda_max` (a line or a point).
    pub min_planarity_ratio: f64,
}

impl Default for NormalConfig {
    fn default() -> Self {
        Self { k_neighbours: 10, sensor_origin_m: DVec3::ZERO, min_planarity_ratio: 1e-6 }
    }
}

/// A kd-tree over a cloud for k-nearest-neighbour queries (built once, queried in parallel).
pub(crate) struct NeighbourIndex {
    entries: Vec<[f64; 3]>,
    tree: NeighbourTree,
}

impl NeighbourIndex {
    /// Index `points_m` (every point must be finite).
    pub fn new(points_m: &[DVec3]) -> Result<Self> {
        if let Some(i) = points_m.iter().position(|p| !p.is_finite()) {
            return Err(Error::InvalidInput(format!("point {i} is not finite: {:?}", points_m[i])));
        }
        let entries: Vec<[f64; 3]> = points_m.iter().map(|p| p.to_array()).collect();
        let tree: NeighbourTree = NeighbourTree::new_from_slice(&entries)
            .map_err(|e| Error::InvalidInput(format!("kd-tree construction failed: {e:?}")))?;
        Ok(Self { entries, tree })
    }

    fn k(&self, k: usize) -> Result<NonZero<usize>> {
        NonZero::new(k.min(self.entries.len()))
            .ok_or_else(|| Error::InvalidInput("k-nearest neighbours of an empty cloud or with k = 0".into()))
    }

    fn query(&self, q: &[f64; 3], k: NonZero<usize>) -> Vec<u32> {
        self.tree.query(q).nearest_n::<SquaredEuclidean<f64>>(k).execute().iter().map(|r| r.item).collect()
    }

    /// The `k` nearest indexed points to every indexed point (itself first), sorted by distance.
    pub fn all(&self, k: usize) -> Result<Vec<Vec<u32>>> {
        let k = self.k(k)?;
        Ok(self.entries.par_iter().map(|q| self.query(q, k)).collect())
    }

    /// The `k` nearest indexed points with `keep[i]` to each query, sorted by distance (fewer when
    /// fewer are kept): the kept prefix of ever longer neighbour lists.
    pub fn kept_of(&self, queries_m: &[DVec3], k: usize, keep: &[bool]) -> Result<Vec<Vec<u32>>> {
        self.k(k)?;
        Ok(queries_m
            .par_iter()
            .map(|q| {
                let q = q.to_array();
                let mut n = k + 4;
                loop {
                    let n_clamped = n.min(self.entries.len());
                    let list = NonZero::new(n_clamped).map_or_else(Vec::new, |n| self.query(&q, n));
                    let kept: Vec<u32> = list.iter().copied().filter(|&i| keep[i as usize]).take(k).collect();
                    if kept.len() == k || n_clamped == self.entries.len() {
                        return kept;
                    }
                    n *= 2;
                }
            })
            .collect())
    }
}

/// Indices of the `k` nearest points of `points_m` to every point (itself first), sorted by distance.
pub(crate) fn k_nearest_all(points_m: &[DVec3], k: usize) -> Result<Vec<Vec<u32>>> {
    NeighbourIndex::new(points_m)?.all(k)
}

/// One normal per point, `None` where the neighbourhood does not define a plane.
pub fn estimate_normals(points_m: &[DVec3], config: &NormalConfig) -> Result<Vec<Option<DVec3>>> {
    if config.k_neighbours < 3 {
        return Err(Error::InvalidInput(format!("normals need k >= 3 neighbours, got {}", config.k_neighbours)));
    }
    let neighbours = k_nearest_all(points_m, config.k_neighbours)?;
    Ok(normals_from_neighbour_lists(points_m, &neighbours, config))
}

/// [`estimate_normals`] from precomputed neighbour lists (the first `k_neighbours` entries are used).
pub(crate) fn normals_from_neighbour_lists(
    points_m: &[DVec3],
    neighbours: &[Vec<u32>],
    config: &NormalConfig,
) -> Vec<Option<DVec3>> {
    points_m
        .par_iter()
        .zip(neighbours)
        .map(|(&p, idx)| {
            let idx = &idx[..idx.len().min(config.k_neighbours)];
            normal_from_neighbours(p, idx.iter().map(|&i| points_m[i as usize]), config)
        })
        .collect()
}

/// The normal at `point_m` from its neighbourhood (the point itself included when it is one of
/// them): the covariance's smallest eigenvector, oriented towards `config.sensor_origin_m`; `None`
/// for fewer than three neighbours or a neighbourhood that is a line or a point.
pub fn normal_from_neighbours(
    point_m: DVec3,
    neighbours_m: impl Iterator<Item = DVec3> + Clone,
    config: &NormalConfig,
) -> Option<DVec3> {
    let count = neighbours_m.clone().count();
    if count < 3 {
        return None;
    }
    let mean = neighbours_m.clone().fold(DVec3::ZERO, |a, p| a + p) / count as f64;
    // C = 1/n sum (p - mean)(p - mean)^T
    let mut c = [[0.0; 3]; 3];
    for p in neighbours_m {
        let d = (p - mean).to_array();
        for i in 0..3 {
            for j in 0..3 {
                c[i][j] += d[i] * d[j] / count as f64;
            }
        }
    }
    let (values, smallest) = smallest_eigenvector(&c);
    if !(values[2] > 0.0 && values[1] >= config.min_planarity_ratio * values[2]) {
        return None;
    }
    let normal = smallest.normalize_or_zero();
    if normal == DVec3::ZERO || !normal.is_finite() {
        return None;
    }
    // Orient towards the sensor: n . (sensor - p) >= 0.
    Some(if normal.dot(config.sensor_origin_m - point_m) < 0.0 { -normal } else { normal })
}
