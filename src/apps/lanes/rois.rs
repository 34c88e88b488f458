//! Regions of interest from the lane samples: runs of narrow or ambiguous slices per lane, merged
//! across short breaks, in driving order.

use serde::{Deserialize, Serialize};

use super::widths::LaneSample;
use super::LaneOptions;

/// What an ROI flags.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RoiKind {
    /// Narrower than the threshold.
    NarrowLane,
    /// More parallel lines than a lane needs, or a boundary missing over a stretch.
    AmbiguousMarking,
}

impl RoiKind {
    pub fn name(self) -> &'static str {
        match self {
            Self::NarrowLane => "narrow_lane",
            Self::AmbiguousMarking => "ambiguous_marking",
        }
    }
}

/// One centerline pair: the middles of the two markings bounding the lane.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CenterlinePair {
    pub left: [f64; 3],
    pub right: [f64; 3],
    /// False where a boundary was interpolated across a gap.
    pub measured: bool,
}

impl CenterlinePair {
    /// Horizontal distance between the two points, metres.
    pub fn width_m(&self) -> f64 {
        (self.left[0] - self.right[0]).hypot(self.left[1] - self.right[1])
    }
}

/// One region of interest (the `rois.json` record).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Roi {
    pub id: u32,
    pub kind: RoiKind,
    /// Lane id (0: the lane holding the trajectory, negative right of it), when known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lane: Option<i32>,
    /// [left, right] at the start and at the end.
    pub start_pair: [[f64; 3]; 2],
    pub end_pair: [[f64; 3]; 2],
    /// Pairs every slice (20 cm) from start to end.
    pub centerline: Vec<CenterlinePair>,
    pub widths_m: Vec<f64>,
    /// Stations along the trajectory, metres: [start, end].
    pub station_m: [f64; 2],
}

impl Roi {
    /// Every point of the ROI (pairs, left then right).
    pub fn points(&self) -> impl Iterator<Item = [f64; 3]> + '_ {
        self.centerline.iter().flat_map(|p| [p.left, p.right])
    }

    /// The outline: left points forward, right points back.
    pub fn polygon(&self) -> Vec<[f64; 3]> {
        let mut ring: Vec<[f64; 3]> = self.centerline.iter().map(|p| p.left).collect();
        ring.extend(self.centerline.iter().rev().map(|p| p.right));
        ring
    }
}

/// ROIs of the lane samples (sorted by slice, then lane), in driving order, ids from 1.
pub fn build_rois(samples: &[LaneSample], options: &LaneOptions) -> Vec<Roi> {
    let mut lanes: Vec<i32> = samples.iter().map(|s| s.lane).collect();
    lanes.sort_unstable();
    lanes.dedup();
    let merge = (options.roi_merge_gap_m / options.slice_m).round() as i64;
    let mut rois = Vec::new();
    for lane in lanes {
        let of_lane: Vec<&LaneSample> = samples.iter().filter(|s| s.lane == lane).collect();
        for kind in [RoiKind::NarrowLane, RoiKind::AmbiguousMarking] {
            let flagged = |s: &LaneSample| match kind {
                RoiKind::NarrowLane => s.narrow,
                RoiKind::AmbiguousMarking => s.ambiguous,
            };
            let mut run: Option<(usize, usize)> = None;
            let close = |run: (usize, usize), rois: &mut Vec<Roi>| {
                let part = &of_lane[run.0..=run.1];
                let length_m = (part[part.len() - 1].slice - part[0].slice + 1) as f64 * options.slice_m;
                if length_m >= options.roi_min_length_m {
                    rois.push(roi_of(part, kind, lane, options));
                }
            };
            for (k, s) in of_lane.iter().enumerate() {
                if !flagged(s) {
                    continue;
                }
                run = match run {
                    Some((a, b)) if s.slice - of_lane[b].slice <= merge + 1 => Some((a, k)),
                    Some(done) => {
                        close(done, &mut rois);
                        Some((k, k))
                    }
                    None => Some((k, k)),
                };
            }
            if let Some(done) = run {
                close(done, &mut rois);
            }
        }
    }
    rois.sort_by(|a, b| {
        (a.station_m[0], a.lane).partial_cmp(&(b.station_m[0], b.lane)).unwrap_or(std::cmp::Ordering::Equal)
    });
    for (k, r) in rois.iter_mut().enumerate() {
        r.id = k as u32 + 1;
    }
    rois
}

fn roi_of(part: &[&LaneSample], kind: RoiKind, lane: i32, options: &LaneOptions) -> Roi {
    let centerline: Vec<CenterlinePair> =
        part.iter().map(|s| CenterlinePair { left: s.left_m, right: s.right_m, measured: s.measured }).collect();
    let (first, last) = (part[0], part[part.len() - 1]);
    Roi {
        id: 0,
        kind,
        lane: Some(lane),
        start_pair: [first.left_m, first.right_m],
        end_pair: [last.left_m, last.right_m],
        widths_m: part.iter().map(|s| s.width_m).collect(),
        centerline,
        station_m: [first.station_m - 0.5 * options.slice_m, last.station_m + 0.5 * options.slice_m],
    }
}
