//! Lane extraction scored against the lanes scenario's truth: marking-point precision, recall and
//! F1, width error, and how much of the true narrow/ambiguous length the ROIs cover (and how much
//! ROI length is false).

use std::collections::HashMap;
use std::path::Path;

use glam::{DVec2, DVec3};
use serde::Serialize;

use super::lanes_layout::road_paint;
use super::lanes_truth::{LanesTruth, TruthLaneSample};
use crate::apps::lanes::rois::{Roi, RoiKind};
use crate::apps::lanes::widths::LaneSample;
use crate::io::{open_point_cloud, ExtraValues};
use crate::trajectory::Trajectory;
use crate::{Error, Result};

/// An extracted sample matches the truth sample whose lane centre is within this distance, metres.
pub const MATCH_DISTANCE_M: f64 = 1.0;

/// The scores.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LaneScore {
    /// Returns on paint within the range gate / marking points found / found on paint.
    pub true_marking_points: u64,
    pub found_marking_points: u64,
    pub correct_marking_points: u64,
    pub marking_precision: f64,
    pub marking_recall: f64,
    pub marking_f1: f64,
    /// Lane samples matched to a truth sample (all and measured), and those without a match.
    pub width_samples: usize,
    pub unmatched_width_samples: usize,
    pub median_width_error_m: f64,
    pub p95_width_error_m: f64,
    pub median_width_error_measured_m: f64,
    /// True narrow/ambiguous length, and the part of it inside an ROI of the same kind, metres.
    pub true_roi_length_m: f64,
    pub covered_roi_length_m: f64,
    pub roi_recall: f64,
    /// ROI length, and the part of it over no true stretch of its kind, metres.
    pub roi_length_m: f64,
    pub false_roi_length_m: f64,
    pub false_roi_fraction: f64,
}

fn percentile(values: &mut [f64], q: f64) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    values.sort_by(f64::total_cmp);
    values[((values.len() - 1) as f64 * q).round() as usize]
}

/// Truth samples by 1 m cell of their lane centre.
struct TruthIndex<'a> {
    cells: HashMap<(i64, i64), Vec<(i32, &'a TruthLaneSample)>>,
}

impl<'a> TruthIndex<'a> {
    fn new(truth: &'a LanesTruth) -> Self {
        let mut cells: HashMap<(i64, i64), Vec<(i32, &TruthLaneSample)>> = HashMap::new();
        for lane in &truth.lanes {
            for s in &lane.samples {
                let c = s.center_m();
                cells.entry((c[0].floor() as i64, c[1].floor() as i64)).or_default().push((lane.lane, s));
            }
        }
        Self { cells }
    }

    fn nearest(&self, p: [f64; 3]) -> Option<&'a TruthLaneSample> {
        let (cx, cy) = (p[0].floor() as i64, p[1].floor() as i64);
        let mut best: Option<(f64, &TruthLaneSample)> = None;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for (_, s) in self.cells.get(&(cx + dx, cy + dy)).into_iter().flatten() {
                    let c = s.center_m();
                    let d = (c[0] - p[0]).hypot(c[1] - p[1]);
                    if d <= MATCH_DISTANCE_M && best.is_none_or(|(bd, _)| d < bd) {
                        best = Some((d, s));
                    }
                }
            }
        }
        best.map(|(_, s)| s)
    }
}

fn flagged(s: &TruthLaneSample, kind: RoiKind) -> bool {
    match kind {
        RoiKind::NarrowLane => s.narrow,
        RoiKind::AmbiguousMarking => s.ambiguous,
    }
}

fn inside(polygon: &[DVec2], p: DVec2) -> bool {
    let mut inside = false;
    let n = polygon.len();
    for i in 0..n {
        let (a, b) = (polygon[i], polygon[(i + n - 1) % n]);
        if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y) {
            inside = !inside;
        }
    }
    inside
}

/// Marking points: which returns of the truth LiDAR file lie on paint (ground hits only) within
/// `max_range_m` of the LiDAR (the extraction's gate, positions from `trajectory` and
/// `body_from_lidar`), against the `source_index` of the marking points file.
pub fn score_marking_points(
    truth: &LanesTruth,
    truth_laz: &Path,
    marking_laz: &Path,
    trajectory: &Trajectory,
    body_from_lidar: &crate::geometry::Pose,
    max_range_m: f64,
) -> Result<(u64, u64, u64)> {
    let road = road_paint(&truth.config);
    let mut found: Vec<u32> = Vec::new();
    let mut reader = open_point_cloud(marking_laz)?;
    while let Some(chunk) = reader.next_chunk(1 << 20)? {
        match chunk.extra_field("source_index").map(|f| &f.values) {
            Some(ExtraValues::U32(v)) => found.extend_from_slice(v),
            _ => {
                return Err(Error::Format {
                    path: marking_laz.into(),
                    record: None,
                    message: "no source_index field".into(),
                })
            }
        }
    }
    found.sort_unstable();
    let mut reader = open_point_cloud(truth_laz)?;
    let (mut index, mut truth_count, mut correct) = (0u64, 0u64, 0u64);
    while let Some(chunk) = reader.next_chunk(1 << 20)? {
        let ids = match chunk.extra_field("object_id").map(|f| &f.values) {
            Some(ExtraValues::U32(v)) => v.clone(),
            _ => {
                return Err(Error::Format {
                    path: truth_laz.into(),
                    record: None,
                    message: "no object_id field".into(),
                })
            }
        };
        let times = chunk.gps_time_s.clone().unwrap_or_default();
        for (i, p) in chunk.positions_m.iter().enumerate() {
            let k = index + i as u64;
            let painted = ids[i] == 0 && road.is_painted(p.x, p.y) && {
                let origin = times
                    .get(i)
                    .and_then(|&t| trajectory.world_from_body_at(t).ok())
                    .map(|w| (w * *body_from_lidar).translation);
                origin.is_some_and(|o: DVec3| o.distance(*p) <= max_range_m)
            };
            let hit = u32::try_from(k).is_ok_and(|k| found.binary_search(&k).is_ok());
            truth_count += u64::from(painted);
            correct += u64::from(painted && hit);
        }
        index += chunk.len() as u64;
    }
    Ok((truth_count, found.len() as u64, correct))
}

/// The full score, from the marking counts of [`score_marking_points`], the lane samples and ROIs.
pub fn score_lanes(truth: &LanesTruth, marking: (u64, u64, u64), samples: &[LaneSample], rois: &[Roi]) -> LaneScore {
    let (t, f, c) = marking;
    let precision = c as f64 / (f as f64).max(1.0);
    let recall = c as f64 / (t as f64).max(1.0);
    let index = TruthIndex::new(truth);
    let (mut all, mut measured, mut unmatched) = (Vec::new(), Vec::new(), 0usize);
    for s in samples {
        match index.nearest(s.center_m()) {
            Some(tr) => {
                let e = (s.width_m - tr.width_m).abs();
                all.push(e);
                if s.measured {
                    measured.push(e);
                }
            }
            None => unmatched += 1,
        }
    }
    let step = truth.sample_step_m;
    let polygons: Vec<(RoiKind, Vec<DVec2>, [f64; 4])> = rois
        .iter()
        .map(|r| {
            let ring: Vec<DVec2> = r.polygon().iter().map(|p| DVec2::new(p[0], p[1])).collect();
            let bb = ring.iter().fold([f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY], |b, p| {
                [b[0].min(p.x), b[1].min(p.y), b[2].max(p.x), b[3].max(p.y)]
            });
            (r.kind, ring, bb)
        })
        .collect();
    let (mut true_len, mut covered) = (0.0, 0.0);
    for lane in &truth.lanes {
        for s in &lane.samples {
            for kind in [RoiKind::NarrowLane, RoiKind::AmbiguousMarking] {
                if !flagged(s, kind) {
                    continue;
                }
                true_len += step;
                let c = s.center_m();
                let p = DVec2::new(c[0], c[1]);
                let hit = polygons.iter().any(|(k, ring, bb)| {
                    *k == kind && p.x >= bb[0] && p.x <= bb[2] && p.y >= bb[1] && p.y <= bb[3] && inside(ring, p)
                });
                if hit {
                    covered += step;
                }
            }
        }
    }
    let (mut roi_len, mut false_len) = (0.0, 0.0);
    for r in rois {
        let slice =
            if r.centerline.len() > 1 { (r.station_m[1] - r.station_m[0]) / r.centerline.len() as f64 } else { step };
        for pair in &r.centerline {
            let c = [0, 1, 2].map(|i| 0.5 * (pair.left[i] + pair.right[i]));
            roi_len += slice;
            if !index.nearest(c).is_some_and(|tr| flagged(tr, r.kind)) {
                false_len += slice;
            }
        }
    }
    LaneScore {
        true_marking_points: t,
        found_marking_points: f,
        correct_marking_points: c,
        marking_precision: precision,
        marking_recall: recall,
        marking_f1: if precision + recall > 0.0 { 2.0 * precision * recall / (precision + recall) } else { 0.0 },
        width_samples: all.len(),
        unmatched_width_samples: unmatched,
        median_width_error_m: percentile(&mut all.clone(), 0.5),
        p95_width_error_m: percentile(&mut all, 0.95),
        median_width_error_measured_m: percentile(&mut measured, 0.5),
        true_roi_length_m: true_len,
        covered_roi_length_m: covered,
        roi_recall: covered / true_len.max(1e-9),
        roi_length_m: roi_len,
        false_roi_length_m: false_len,
        false_roi_fraction: false_len / roi_len.max(1e-9),
    }
}
