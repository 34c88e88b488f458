//! The bounded local map odometry registers against: a voxel hash of recent scans in the world
//! frame (as KISS-ICP's `VoxelHashMap`), at most N points per voxel, far voxels dropped.

use foldhash::fast::FixedState;
use glam::DVec3;
use hashbrown::HashMap;

use crate::registration::voxel_key;
use crate::{Error, Result};

/// One voxel's points, in insertion order.
#[derive(Debug, Clone)]
struct Voxel {
    key: [i64; 3],
    points_m: Vec<DVec3>,
}

/// A voxel hash map of world points; its size is bounded by `max_points_per_voxel` and by the
/// voxels within `max_distance_m` of the sensor (see [`LocalMap::remove_far_from`]).
#[derive(Debug, Clone)]
pub struct LocalMap {
    voxel_m: f64,
    max_points_per_voxel: usize,
    max_distance_m: f64,
    /// Voxels in a deterministic order (insertion, with swap-removal), so that the points handed to
    /// ICP do not depend on hashing or threads.
    voxels: Vec<Voxel>,
    index: HashMap<[i64; 3], usize, FixedState>,
    points: usize,
}

impl LocalMap {
    /// An empty map of voxels `voxel_m` wide holding at most `max_points_per_voxel` each, dropping
    /// voxels farther than `max_distance_m` from the sensor.
    pub fn new(voxel_m: f64, max_points_per_voxel: usize, max_distance_m: f64) -> Result<Self> {
        if !(voxel_m.is_finite() && voxel_m > 0.0 && max_distance_m.is_finite() && max_distance_m > 0.0) {
            return Err(Error::InvalidInput(format!(
                "local map voxel ({voxel_m} m) and max distance ({max_distance_m} m) must be positive"
            )));
        }
        if max_points_per_voxel == 0 {
            return Err(Error::InvalidInput("the local map needs at least one point per voxel".into()));
        }
        Ok(Self {
            voxel_m,
            max_points_per_voxel,
            max_distance_m,
            voxels: Vec::new(),
            index: HashMap::with_hasher(FixedState::default()),
            points: 0,
        })
    }

    /// Add world points: each goes to its voxel unless that voxel is full (KISS-ICP's rule: the
    /// first points of a voxel stay, so a static surface is not re-sampled by every scan).
    pub fn add(&mut self, points_in_world_m: &[DVec3]) {
        for &p in points_in_world_m {
            let key = voxel_key(p, self.voxel_m);
            let slot = *self.index.entry(key).or_insert_with(|| {
                self.voxels.push(Voxel { key, points_m: Vec::with_capacity(4) });
                self.voxels.len() - 1
            });
            let voxel = &mut self.voxels[slot];
            if voxel.points_m.len() < self.max_points_per_voxel {
                voxel.points_m.push(p);
                self.points += 1;
            }
        }
    }

    /// Drop the voxels whose first point lies farther than the max distance from `sensor_m`.
    pub fn remove_far_from(&mut self, sensor_m: DVec3) {
        let max_sq = self.max_distance_m * self.max_distance_m;
        let mut i = 0;
        while i < self.voxels.len() {
            let far = self.voxels[i].points_m.first().is_none_or(|p| (*p - sensor_m).length_squared() > max_sq);
            if far {
                let gone = self.voxels.swap_remove(i);
                self.points -= gone.points_m.len();
                self.index.remove(&gone.key);
                if let Some(moved) = self.voxels.get(i) {
                    self.index.insert(moved.key, i);
                }
            } else {
                i += 1;
            }
        }
    }

    /// Drop every point.
    pub fn clear(&mut self) {
        self.voxels.clear();
        self.index.clear();
        self.points = 0;
    }

    /// Every point, voxel by voxel in the map's deterministic order.
    pub fn points_m(&self) -> Vec<DVec3> {
        let mut out = Vec::with_capacity(self.points);
        for v in &self.voxels {
            out.extend_from_slice(&v.points_m);
        }
        out
    }

    /// Points held.
    pub fn len(&self) -> usize {
        self.points
    }

    /// True when the map holds no point.
    pub fn is_empty(&self) -> bool {
        self.points == 0
    }

    /// Voxels held.
    pub fn voxel_count(&self) -> usize {
        self.voxels.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn voxels_cap_their_points_and_far_voxels_go() {
        let mut map = LocalMap::new(1.0, 3, 10.0).unwrap();
        let near: Vec<DVec3> = (0..10).map(|i| DVec3::new(0.5, 0.5, 0.05 * f64::from(i))).collect();
        map.add(&near);
        assert_eq!((map.len(), map.voxel_count()), (3, 1), "one voxel keeps its first three points");
        map.add(&[DVec3::new(20.5, 0.5, 0.5), DVec3::new(-3.5, 0.5, 0.5)]);
        assert_eq!(map.voxel_count(), 3);
        map.remove_far_from(DVec3::ZERO);
        assert_eq!((map.len(), map.voxel_count()), (4, 2), "the voxel 20 m away is dropped");
        assert_eq!(map.points_m()[..3], near[..3]);
        // The swap-removal kept the index right: adding to the moved voxel finds it.
        map.add(&[DVec3::new(-3.4, 0.4, 0.4)]);
        assert_eq!((map.len(), map.voxel_count()), (5, 2));
    }
}
