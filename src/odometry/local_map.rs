//! The bounded local map odometry registers against: a voxel hash of recent scans in the world
//! frame (as KISS-ICP's `VoxelHashMap`), at most N points per voxel, far voxels dropped, with
//! per-point normals cached between scans.

use foldhash::fast::FixedState;
use glam::DVec3;
use hashbrown::HashMap;
use rayon::prelude::*;

use super::fine_target::{fine_cells, merge_in_key_order, nests, FineCell};
use crate::registration::FinestTarget;
use crate::registration::{normal_from_neighbours, voxel_key, NormalConfig};
use crate::{Error, Result};

/// Neighbours of a normal, the point itself included (as `registration::NormalConfig`'s default).
const NORMAL_NEIGHBOURS: usize = 10;

/// One voxel's points, in insertion order, and their normals.
#[derive(Debug, Clone)]
struct Voxel {
    key: [i64; 3],
    points_m: Vec<DVec3>,
    /// One per point (None = no plane there), estimated when the voxel held `normals_at` points.
    normals: Vec<Option<DVec3>>,
    normals_at: usize,
    /// The last [`LocalMap::add`] call that added a point here (its dirty mark).
    touched: u64,
    /// Its finest-registration cells (empty without [`LocalMap::with_fine_voxel`]).
    fine: Vec<FineCell>,
}

/// One neighbour voxel's points for a normal: where its candidate indices start, and its box's
/// lowest corner.
struct Candidates<'a> {
    points_m: &'a [DVec3],
    first: usize,
    lo_m: DVec3,
}

/// Slack on a box gap, metres: far above the rounding of `floor(p / voxel)` and of squared
/// distances, so a skipped box never holds a point that would have entered.
const GAP_SLACK_M: f64 = 1e-6;

impl Candidates<'_> {
    /// A lower bound of the squared distance from `p` to any point of the voxel (edge `voxel_m`).
    fn gap_sq_m2(&self, p: DVec3, voxel_m: f64) -> f64 {
        let below = self.lo_m - p;
        let above = p - (self.lo_m + voxel_m);
        let gap = (below.max(above) - GAP_SLACK_M).max(DVec3::ZERO);
        gap.length_squared()
    }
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
    /// Count of [`LocalMap::add`] calls.
    adds: u64,
    /// Edge of the finest registration voxels kept per map voxel (None = not kept).
    fine_voxel_m: Option<f64>,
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
            adds: 0,
            fine_voxel_m: None,
        })
    }

    /// Also keep, per map voxel, the finest registration voxels of edge `fine_voxel_m` (see
    /// [`Self::fine_target`]); an empty map only, and only where they nest in the map voxels
    /// (`map voxel = 2^k fine_voxel_m`): otherwise the map is returned unchanged.
    pub fn with_fine_voxel(mut self, fine_voxel_m: f64) -> Self {
        if self.voxels.is_empty() && nests(fine_voxel_m, self.voxel_m) {
            self.fine_voxel_m = Some(fine_voxel_m);
        }
        self
    }

    /// The finest target of a registration against the map: what downsampling
    /// [`Self::points_and_normals`] to the fine voxel gives (bit for bit), from the cells kept per
    /// map voxel. None without [`Self::with_fine_voxel`].
    pub fn fine_target(&self) -> Option<FinestTarget> {
        self.fine_voxel_m?;
        Some(merge_in_key_order(self.voxels.iter().map(|v| v.fine.as_slice())))
    }

    /// Add world points seen from `sensor_m`: each goes to its voxel unless that voxel is full
    /// (KISS-ICP's rule: the first points of a voxel stay, so a static surface is not re-sampled by
    /// every scan). Then the normals of every voxel that grew to twice the points its normals were
    /// estimated with, or filled up, are estimated again (so a voxel's normals are estimated
    /// about log2(max points) times in its life, not once per scan); the points added to other
    /// voxels get their own normal now, so no map point waits without one.
    ///
    /// A point's normal comes from its `NORMAL_NEIGHBOURS` nearest map points within the 27 voxels
    /// around its own (ties by the voxels' order), oriented towards `sensor_m`.
    pub fn add(&mut self, points_in_world_m: &[DVec3], sensor_m: DVec3) {
        self.adds += 1;
        let stamp = self.adds;
        let mut touched = Vec::new();
        for &p in points_in_world_m {
            let key = voxel_key(p, self.voxel_m);
            let slot = *self.index.entry(key).or_insert_with(|| {
                self.voxels.push(Voxel {
                    key,
                    points_m: Vec::with_capacity(4),
                    normals: Vec::new(),
                    normals_at: 0,
                    touched: 0,
                    fine: Vec::new(),
                });
                self.voxels.len() - 1
            });
            let voxel = &mut self.voxels[slot];
            if voxel.points_m.len() < self.max_points_per_voxel {
                voxel.points_m.push(p);
                self.points += 1;
                if voxel.touched != stamp {
                    voxel.touched = stamp;
                    touched.push(slot);
                }
            }
        }
        // A voxel that doubled (or filled) since its last estimate gets all its normals again; in
        // the other touched voxels only the points just added get one, from the same neighbourhood
        // rule, so new geometry at the map's edge constrains the next scan at once.
        let work: Vec<(usize, usize)> = touched
            .iter()
            .map(|&slot| {
                let v = &self.voxels[slot];
                let n = v.points_m.len();
                let due = n >= 2 * v.normals_at || (n == self.max_points_per_voxel && v.normals_at < n);
                (slot, if due { 0 } else { v.normals.len() })
            })
            .collect();
        let config =
            NormalConfig { k_neighbours: NORMAL_NEIGHBOURS, sensor_origin_m: sensor_m, ..NormalConfig::default() };
        let fresh: Vec<Vec<Option<DVec3>>> =
            work.par_iter().map(|&(slot, from)| self.voxel_normals(slot, from, &config)).collect();
        for ((slot, from), normals) in work.into_iter().zip(fresh) {
            let v = &mut self.voxels[slot];
            if from == 0 {
                v.normals_at = v.points_m.len();
            }
            v.normals.truncate(from);
            v.normals.extend(normals);
        }
        // The touched voxels' fine cells from their new points and normals.
        if let Some(fine_m) = self.fine_voxel_m {
            let fresh: Vec<Vec<FineCell>> = touched
                .par_iter()
                .map(|&slot| fine_cells(&self.voxels[slot].points_m, &self.voxels[slot].normals, fine_m))
                .collect();
            for (slot, cells) in touched.into_iter().zip(fresh) {
                self.voxels[slot].fine = cells;
            }
        }
    }

    /// Fresh normals of the points `from..` of the voxel at `slot`, from the map points of the 27
    /// voxels around it.
    fn voxel_normals(&self, slot: usize, from: usize, config: &NormalConfig) -> Vec<Option<DVec3>> {
        let [x, y, z] = self.voxels[slot].key;
        // The 27 voxels' points in place (no copy), in this order: a candidate's index is its
        // position in the concatenation (`first` + its position in its voxel).
        let mut candidates: Vec<Candidates> = Vec::with_capacity(27);
        let mut first = 0;
        let mut own = 0;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let key = [x + dx, y + dy, z + dz];
                    if let Some(&s) = self.index.get(&key) {
                        if s == slot {
                            own = candidates.len();
                        }
                        let lo_m = DVec3::new(key[0] as f64, key[1] as f64, key[2] as f64) * self.voxel_m;
                        let points_m = self.voxels[s].points_m.as_slice();
                        candidates.push(Candidates { points_m, first, lo_m });
                        first += points_m.len();
                    }
                }
            }
        }
        let k = NORMAL_NEIGHBOURS.min(first);
        // Visited own voxel first, then the others in order, each skipped when its box lies farther
        // than the k-th nearest so far (none of its points could enter).
        let visit: Vec<usize> = std::iter::once(own).chain((0..candidates.len()).filter(|&c| c != own)).collect();
        let mut nearest: Vec<(f64, usize, DVec3)> = Vec::with_capacity(k + 1);
        self.voxels[slot].points_m[from..]
            .iter()
            .map(|&p| {
                nearest.clear();
                for &c in &visit {
                    let cand = &candidates[c];
                    if nearest.len() == k && nearest.last().is_some_and(|w| cand.gap_sq_m2(p, self.voxel_m) > w.0) {
                        continue;
                    }
                    for (j, &q) in cand.points_m.iter().enumerate() {
                        let entry = (q - p).length_squared();
                        let index = cand.first + j;
                        if nearest.len() == k && nearest.last().is_some_and(|w| (entry, index) >= (w.0, w.1)) {
                            continue;
                        }
                        let at = nearest.partition_point(|w| (w.0, w.1) < (entry, index));
                        nearest.insert(at, (entry, index, q));
                        nearest.truncate(k);
                    }
                }
                normal_from_neighbours(p, nearest.iter().map(|w| w.2), config)
            })
            .collect()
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

    /// Every point with its cached normal, in [`Self::points_m`]'s order.
    pub fn points_and_normals(&self) -> (Vec<DVec3>, Vec<Option<DVec3>>) {
        let mut points = Vec::with_capacity(self.points);
        let mut normals = Vec::with_capacity(self.points);
        for v in &self.voxels {
            points.extend_from_slice(&v.points_m);
            normals.extend_from_slice(&v.normals);
        }
        (points, normals)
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
        map.add(&near, DVec3::ZERO);
        assert_eq!((map.len(), map.voxel_count()), (3, 1), "one voxel keeps its first three points");
        map.add(&[DVec3::new(20.5, 0.5, 0.5), DVec3::new(-3.5, 0.5, 0.5)], DVec3::ZERO);
        assert_eq!(map.voxel_count(), 3);
        map.remove_far_from(DVec3::ZERO);
        assert_eq!((map.len(), map.voxel_count()), (4, 2), "the voxel 20 m away is dropped");
        assert_eq!(map.points_m()[..3], near[..3]);
        // The swap-removal kept the index right: adding to the moved voxel finds it.
        map.add(&[DVec3::new(-3.4, 0.4, 0.4)], DVec3::ZERO);
        assert_eq!((map.len(), map.voxel_count()), (5, 2));
    }

    #[test]
    fn cached_normals_are_the_plane_normals_and_refresh_as_voxels_double() {
        // A tilted plane z = 0.2 x + 5, sampled on a 0.25 m lattice, seen from above at 10 m.
        let plane = |x: f64, y: f64| DVec3::new(x, y, 0.2 * x + 5.0);
        let truth = DVec3::new(-0.2, 0.0, 1.0).normalize();
        let mut map = LocalMap::new(1.0, 40, 100.0).unwrap();
        let batch = |offset: f64| -> Vec<DVec3> {
            (0..16)
                .flat_map(|i| (0..16).map(move |j| plane(0.25 * f64::from(i) + offset, 0.25 * f64::from(j) + offset)))
                .collect()
        };
        map.add(&batch(0.0), DVec3::new(2.0, 2.0, 15.0));
        let (points, normals) = map.points_and_normals();
        assert_eq!(points.len(), normals.len());
        let inner: Vec<DVec3> = points
            .iter()
            .zip(&normals)
            .filter(|(p, _)| (0.6..3.0).contains(&p.x) && (0.6..3.0).contains(&p.y))
            .map(|(_, n)| n.expect("a plane point has a normal"))
            .collect();
        assert!(!inner.is_empty());
        for n in &inner {
            assert!(n.dot(truth) > 1.0 - 1e-9, "normal {n:?} faces the sensor along the plane normal");
        }
        // A second batch in the same voxels (16 + 16 of at most 40 points): the voxels doubled, so every normal is fresh
        // (none waits without one); a third tiny batch gets its normal at once, from its neighbours.
        map.add(&batch(0.125), DVec3::new(2.0, 2.0, 15.0));
        let (_, normals) = map.points_and_normals();
        let interior = normals.iter().filter(|n| n.is_some()).count();
        assert!(interior > normals.len() * 9 / 10, "{interior} of {}", normals.len());
        map.add(&[plane(1.51, 1.52)], DVec3::new(2.0, 2.0, 15.0));
        let (_, after) = map.points_and_normals();
        assert_eq!(after.len(), normals.len() + 1);
        assert_eq!(after.iter().filter(|n| n.is_none()).count(), normals.iter().filter(|n| n.is_none()).count());
        let (points, after) = map.points_and_normals();
        let added = points.iter().position(|p| *p == plane(1.51, 1.52)).expect("the added point is in the map");
        assert!(after[added].is_some_and(|n| n.dot(truth) > 1.0 - 1e-9), "{:?}", after[added]);
    }

    #[test]
    fn kept_fine_target_is_the_downsampled_map_bit_for_bit() {
        // Three walls and a floor, added in overlapping batches from moving sensors, with far
        // voxels dropped in between: the kept cells must equal downsampling the whole map.
        let room = |shift: f64| -> Vec<DVec3> {
            let mut out = Vec::new();
            for i in 0..60 {
                for j in 0..12 {
                    let (u, v) = (0.37 * f64::from(i) + shift, 0.29 * f64::from(j));
                    out.push(DVec3::new(u, v - 1.7, -1.9 + 0.01 * (u * 3.0).sin()));
                    out.push(DVec3::new(u, 4.1 + 0.02 * v.cos(), v - 1.9));
                    out.push(DVec3::new(u, -4.3, v - 1.9));
                }
            }
            out
        };
        let mut map = LocalMap::new(1.0, 20, 15.0).unwrap().with_fine_voxel(0.5);
        assert!(LocalMap::new(1.0, 20, 15.0).unwrap().with_fine_voxel(0.3).fine_target().is_none());
        for k in 0..4 {
            let sensor = DVec3::new(3.0 * f64::from(k), 0.0, 0.0);
            map.add(&room(0.13 * f64::from(k)), sensor);
            map.remove_far_from(sensor);
            let (points, normals) = map.points_and_normals();
            let whole = crate::registration::voxel_downsample_with_normals(&points, None, &normals, 0.5).unwrap();
            let kept = map.fine_target().expect("0.5 m nests in 1 m");
            assert_eq!(kept.points_m, whole.points_m, "batch {k}");
            assert_eq!(kept.weights, whole.weights, "batch {k}");
            assert_eq!(kept.normals, whole.normals, "batch {k}");
            assert!(kept.normals.iter().filter(|n| n.is_some()).count() > kept.normals.len() / 2);
        }
    }
}
