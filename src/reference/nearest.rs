//! Brute-force and kd-tree (kiddo) nearest neighbours: independent oracles for the voxel hash grid.

use glam::DVec3;
use kiddo::{ImmutableKdTree, SquaredEuclidean};

use crate::geometry::voxel_hash_layout::Neighbour;
use crate::{Error, Result};

/// Nearest point of `points_m` to `query_m` with squared distance `<= max_distance_m^2`, by scanning
/// every point; ties go to the smaller index (the grid's rule).
pub fn brute_force_nearest(points_m: &[DVec3], query_m: DVec3, max_distance_m: f64) -> Option<Neighbour> {
    let limit_sq_m2 = max_distance_m * max_distance_m;
    let mut best: Option<Neighbour> = None;
    for (i, &p) in points_m.iter().enumerate() {
        let d_sq = (query_m - p).length_squared();
        // Strict `<` in index order keeps the first (smallest) index at a tie.
        if d_sq <= limit_sq_m2 && best.is_none_or(|b| d_sq < b.distance_sq_m2) {
            best = Some(Neighbour { index: i as u32, distance_sq_m2: d_sq });
        }
    }
    best
}

/// kiddo's immutable kd-tree over a cloud, for unbounded nearest-neighbour checks.
pub struct KdTreeReference {
    tree: ImmutableKdTree<f64, 3>,
}

impl KdTreeReference {
    /// Build over `points_m` (at least one point).
    pub fn new(points_m: &[DVec3]) -> Result<Self> {
        let entries: Vec<[f64; 3]> = points_m.iter().map(|p| p.to_array()).collect();
        let tree = ImmutableKdTree::new_from_slice(&entries)
            .map_err(|e| Error::InvalidInput(format!("kd-tree construction failed: {e:?}")))?;
        Ok(Self { tree })
    }

    /// Nearest point (index, squared distance) whatever its distance.
    pub fn nearest(&self, query_m: DVec3) -> Neighbour {
        let hit = self.tree.query(&query_m.to_array()).nearest_one::<SquaredEuclidean<f64>>().execute();
        Neighbour { index: hit.item, distance_sq_m2: hit.distance }
    }
}
