//! Why a colorize run coloured few or no points: the point cloud's extent and times compared with
//! the trajectory's and the images' (wrong frame / CRS, wrong time base), in plain sentences.

use std::collections::HashSet;

use glam::DVec3;
use serde::Serialize;

use super::image_catalog::ImageCatalog;
use crate::trajectory::Trajectory;

/// Below this coloured fraction a run is diagnosed (and the CLI warns with the diagnosis).
pub const DIAGNOSE_BELOW_COLORED_FRACTION: f64 = 0.5;

/// Point cloud bounds this far (metres) from the trajectory's bounds cannot be seen by its cameras:
/// reported as a frame / CRS mismatch (cameras see ~100 m; a wrong UTM zone or a local frame is
/// kilometres off).
pub const FAR_FROM_TRAJECTORY_M: f64 = 500.0;

/// Every this many points is checked against the trajectory's cells.
const FAR_SAMPLE_EVERY: usize = 16;

/// The [`FAR_FROM_TRAJECTORY_M`] cells a trajectory passes through and their 26 neighbours: a
/// point outside them is more than that far from every pose.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TrajectoryCells {
    cells: HashSet<(i64, i64, i64)>,
}

fn cell_of(p: DVec3) -> (i64, i64, i64) {
    let c = (p / FAR_FROM_TRAJECTORY_M).floor();
    (c.x as i64, c.y as i64, c.z as i64)
}

impl TrajectoryCells {
    /// The cells of `trajectory`'s positions, dilated by one.
    pub fn new(trajectory: &Trajectory) -> Self {
        let mut cells = HashSet::new();
        for p in trajectory.poses().iter().map(|p| p.translation).filter(|p| p.is_finite()) {
            let (x, y, z) = cell_of(p);
            for (dx, dy, dz) in (-1..=1).flat_map(|a| (-1..=1).flat_map(move |b| (-1..=1).map(move |c| (a, b, c)))) {
                cells.insert((x + dx, y + dy, z + dz));
            }
        }
        Self { cells }
    }

    /// Whether `p` is more than [`FAR_FROM_TRAJECTORY_M`] from every pose.
    pub fn is_far(&self, p: DVec3) -> bool {
        !self.cells.contains(&cell_of(p))
    }
}

/// Running extent of the points read: bounds of the finite positions, span of the finite times,
/// and how many of a sample lie far from the trajectory.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PointExtent {
    /// (min, max) corner of the finite positions, mapping frame.
    pub bounds_m: Option<(DVec3, DVec3)>,
    /// (earliest, latest) finite GPS time.
    pub time_span_s: Option<(f64, f64)>,
    /// Points checked against the trajectory (every [`FAR_SAMPLE_EVERY`]-th finite one).
    pub sampled: u64,
    /// Of those, points more than [`FAR_FROM_TRAJECTORY_M`] from every pose.
    pub far_from_trajectory: u64,
    trajectory: TrajectoryCells,
}

impl PointExtent {
    /// An empty extent checked against `trajectory`.
    pub fn new(trajectory: &Trajectory) -> Self {
        Self { trajectory: TrajectoryCells::new(trajectory), ..Self::default() }
    }

    /// Take `positions_m` and a chunk's time span into account.
    pub fn add(&mut self, positions_m: &[DVec3], time_span_s: Option<(f64, f64)>) {
        for p in positions_m.iter().step_by(FAR_SAMPLE_EVERY).filter(|p| p.is_finite()) {
            self.sampled += 1;
            self.far_from_trajectory += u64::from(self.trajectory.is_far(*p));
        }
        for p in positions_m.iter().filter(|p| p.is_finite()) {
            self.bounds_m = Some(match self.bounds_m {
                Some((lo, hi)) => (lo.min(*p), hi.max(*p)),
                None => (*p, *p),
            });
        }
        if let Some((a, b)) = time_span_s {
            self.time_span_s = Some(self.time_span_s.map_or((a, b), |(lo, hi)| (lo.min(a), hi.max(b))));
        }
    }
}

/// A diagnosis of a poorly coloured run (`--json`: `diagnosis`).
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct ColorizeDiagnosis {
    /// Distance between the point cloud's bounding box and the trajectory's, metres (0 = they
    /// overlap); None when either is empty.
    pub lidar_to_trajectory_gap_m: Option<f64>,
    /// Offset from the trajectory's box centre to the point cloud's, metres (x, y, z).
    pub lidar_centre_offset_m: Option<[f64; 3]>,
    /// Share of the points (sampled) more than [`FAR_FROM_TRAJECTORY_M`] from every pose.
    pub far_from_trajectory_fraction: f64,
    /// The points' GPS time span, seconds (None: no finite times).
    pub point_time_span_s: Option<(f64, f64)>,
    /// The trajectory's time span, seconds.
    pub trajectory_time_span_s: Option<(f64, f64)>,
    /// The posed images' time span on the trajectory clock, seconds.
    pub image_time_span_s: Option<(f64, f64)>,
    /// What probably went wrong, one sentence each (empty when no cause was found).
    pub causes: Vec<String>,
}

/// Gap between two axis-aligned boxes (0 when they overlap).
fn box_gap_m(a: (DVec3, DVec3), b: (DVec3, DVec3)) -> f64 {
    let below = (b.0 - a.1).max(DVec3::ZERO);
    let above = (a.0 - b.1).max(DVec3::ZERO);
    (below + above).length()
}

/// Whether `[a0, a1]` and `[b0, b1]` are disjoint by more than `pad`.
fn disjoint(a: (f64, f64), b: (f64, f64), pad: f64) -> bool {
    a.1 < b.0 - pad || a.0 > b.1 + pad
}

/// Diagnose a run with `extent` (the points read) against `trajectory` and `catalog`;
/// `time_window_s` is how far from an image's time a point may be and still be coloured.
pub fn diagnose(
    extent: &PointExtent,
    trajectory: &Trajectory,
    catalog: &ImageCatalog,
    time_window_s: f64,
) -> ColorizeDiagnosis {
    let positions: Vec<DVec3> = trajectory.poses().iter().map(|p| p.translation).collect();
    let mut trajectory_extent = PointExtent::default();
    trajectory_extent.add(&positions, None);
    let far_fraction = extent.far_from_trajectory as f64 / extent.sampled.max(1) as f64;
    let images = catalog.images.iter().map(|im| im.trajectory_time_s).filter(|t| t.is_finite());
    let image_time_span_s =
        images.fold(None, |s: Option<(f64, f64)>, t| Some(s.map_or((t, t), |(lo, hi)| (lo.min(t), hi.max(t)))));
    let mut d = ColorizeDiagnosis {
        point_time_span_s: extent.time_span_s,
        trajectory_time_span_s: trajectory.span_s(),
        image_time_span_s,
        far_from_trajectory_fraction: far_fraction,
        ..ColorizeDiagnosis::default()
    };
    if let (Some(points), Some(path)) = (extent.bounds_m, trajectory_extent.bounds_m) {
        let gap = box_gap_m(points, path);
        let offset = (points.0 + points.1) * 0.5 - (path.0 + path.1) * 0.5;
        d.lidar_to_trajectory_gap_m = Some(gap);
        d.lidar_centre_offset_m = Some(offset.to_array());
        if gap > FAR_FROM_TRAJECTORY_M || far_fraction > 0.05 {
            d.causes.push(format!(
                "{:.0} % of the points lie more than {FAR_FROM_TRAJECTORY_M} m from the trajectory (the cloud's \
                 box is {gap:.0} m from the trajectory's, centre offset {:.1}, {:.1}, {:.1} m): wrong frame or \
                 CRS (UTM zone, local vs projected coordinates)?",
                100.0 * far_fraction,
                offset.x,
                offset.y,
                offset.z
            ));
        }
    }
    match extent.time_span_s {
        None if extent.bounds_m.is_some() => d
            .causes
            .push("the points have no GPS time: every image is a candidate, so check the frame and calibration".into()),
        None => d.causes.push("the input has no points with a finite position".into()),
        Some(points) => {
            let range = |(a, b): (f64, f64)| format!("{a:.3} .. {b:.3} s");
            if let Some(path) = d.trajectory_time_span_s.filter(|&path| disjoint(points, path, 0.0)) {
                d.causes.push(format!(
                    "point times {} are outside the trajectory's {}: wrong time base (GPS week seconds vs \
                     adjusted standard GPS time, or a clock offset)?",
                    range(points),
                    range(path)
                ));
            }
            if let Some(images) = image_time_span_s.filter(|&im| disjoint(points, im, time_window_s)) {
                d.causes.push(format!(
                    "point times {} are more than the {time_window_s} s window from every image time ({}): \
                     wrong time base or camera clock offset?",
                    range(points),
                    range(images)
                ));
            }
        }
    }
    d
}
