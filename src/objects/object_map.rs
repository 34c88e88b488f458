//! The object map: supported observations merged per class by spatial clustering (single linkage
//! within the class's merge radius, horizontal distance), each object at the coordinate-wise median
//! of its observations, with its count, spread and first/last time.

use std::collections::HashMap;

use glam::DVec3;
use serde::Serialize;

use super::associate::median;
use super::classes::builtin_class;
use super::observe::Observation;

/// Merge settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MergeOptions {
    /// Objects seen fewer times than this are reported as unconfirmed (kept out of the map's
    /// count and the GeoJSON; one-off false positives).
    pub min_observations: usize,
    /// Use the class-size corrected positions (else the raw visible-surface medians).
    pub corrected: bool,
    /// Merge radius for classes the table gives none, metres.
    pub default_radius_m: f64,
}

impl Default for MergeOptions {
    fn default() -> Self {
        Self { min_observations: 2, corrected: true, default_radius_m: 1.5 }
    }
}

/// One object of the map.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapObject {
    /// 1-based, in order of the object's first observation.
    pub id: usize,
    pub class: String,
    /// Median of the observations' world positions.
    pub position_world: DVec3,
    pub observations: usize,
    /// RMS 3D distance of the observations from `position_world`, metres.
    pub spread_m: f64,
    pub first_time_s: f64,
    pub last_time_s: f64,
    /// Mean confidence of its detections.
    pub mean_confidence: f64,
    /// At least `min_observations` observations.
    pub confirmed: bool,
    /// Indices into the observation list.
    pub members: Vec<usize>,
}

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

/// Merge `observations` (those with a position) into objects. The clusters do not depend on the
/// observations' order (single linkage is order-free); objects are numbered by first member.
pub fn merge_observations(observations: &[Observation], options: &MergeOptions) -> Vec<MapObject> {
    let position = |o: &Observation| if options.corrected { o.corrected } else { o.raw }.map(|f| f.world);
    let supported: Vec<(usize, DVec3)> =
        observations.iter().enumerate().filter_map(|(i, o)| position(o).map(|p| (i, p))).collect();
    let mut parent: Vec<usize> = (0..supported.len()).collect();
    // A hash grid of cell = radius per class: neighbours are in the 3 x 3 cells around.
    let mut grid: HashMap<(String, i64, i64), Vec<usize>> = HashMap::new();
    let radius = |class: &str| builtin_class(class).map_or(options.default_radius_m, |c| c.merge_radius_m);
    for (k, (i, p)) in supported.iter().enumerate() {
        let class = &observations[*i].class;
        let r = radius(class);
        let cell = ((p.x / r).floor() as i64, (p.y / r).floor() as i64);
        for dx in -1..=1 {
            for dy in -1..=1 {
                let Some(list) = grid.get(&(class.clone(), cell.0 + dx, cell.1 + dy)) else { continue };
                for &m in list {
                    if supported[m].1.truncate().distance(p.truncate()) <= r {
                        let (a, b) = (find(&mut parent, k), find(&mut parent, m));
                        parent[a.max(b)] = a.min(b);
                    }
                }
            }
        }
        grid.entry((class.clone(), cell.0, cell.1)).or_default().push(k);
    }
    let mut clusters: Vec<Vec<usize>> = Vec::new();
    let mut slot: HashMap<usize, usize> = HashMap::new();
    for (k, (observation, _)) in supported.iter().enumerate() {
        let root = find(&mut parent, k);
        let s = *slot.entry(root).or_insert_with(|| {
            clusters.push(Vec::new());
            clusters.len() - 1
        });
        clusters[s].push(*observation);
    }
    clusters
        .into_iter()
        .enumerate()
        .map(|(n, members)| {
            let points: Vec<DVec3> = members.iter().filter_map(|&i| position(&observations[i])).collect();
            let axis = |f: fn(&DVec3) -> f64| median(&mut points.iter().map(f).collect::<Vec<_>>()).unwrap_or(f64::NAN);
            let centre = DVec3::new(axis(|p| p.x), axis(|p| p.y), axis(|p| p.z));
            let spread_m =
                (points.iter().map(|p| p.distance_squared(centre)).sum::<f64>() / points.len().max(1) as f64).sqrt();
            let times = members.iter().map(|&i| observations[i].time_s);
            MapObject {
                id: n + 1,
                class: observations[members[0]].class.clone(),
                position_world: centre,
                observations: members.len(),
                spread_m,
                first_time_s: times.clone().fold(f64::INFINITY, f64::min),
                last_time_s: times.fold(f64::NEG_INFINITY, f64::max),
                mean_confidence: members.iter().map(|&i| observations[i].confidence).sum::<f64>()
                    / members.len() as f64,
                confirmed: members.len() >= options.min_observations,
                members,
            }
        })
        .collect()
}
