//! Lanes and widths per slice: the lines present are the candidate boundaries; of two closer than a
//! lane, the weaker is dropped (old paint beside a temporary line) and noted; consecutive boundaries
//! a lane apart make a lane, whose width is the distance between the two markings' middles.

use serde::{Deserialize, Serialize};

use super::lines::MarkingLine;
use super::station::StationLine;
use super::LaneOptions;

/// One lane at one slice.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LaneSample {
    pub slice: i64,
    /// Station along the trajectory, metres.
    pub station_m: f64,
    /// 0: the lane holding the trajectory; negative to its right, positive to its left.
    pub lane: i32,
    pub width_m: f64,
    /// Both boundaries observed within half a metre.
    pub measured: bool,
    /// Middles of the left and right bounding markings (mapping frame), metres.
    pub left_m: [f64; 3],
    pub right_m: [f64; 3],
    pub left_line: u32,
    pub right_line: u32,
    pub narrow: bool,
    pub ambiguous: bool,
}

impl LaneSample {
    pub fn center_m(&self) -> [f64; 3] {
        [0, 1, 2].map(|i| 0.5 * (self.left_m[i] + self.right_m[i]))
    }
}

/// Lane samples of every slice (sorted by slice, then lane).
pub fn lane_samples(lines: &[MarkingLine], station: &StationLine, options: &LaneOptions) -> Vec<LaneSample> {
    let Some(first) = lines.iter().map(|l| l.first_slice).min() else { return Vec::new() };
    let last = lines.iter().map(MarkingLine::last_slice).max().unwrap_or(first);
    let [min_w, max_w] = options.lane_width_range_m;
    let mut out = Vec::new();
    for slice in first..=last {
        let mut present: Vec<(&MarkingLine, f64)> =
            lines.iter().filter_map(|l| l.at(slice).map(|p| (l, p.offset_m))).collect();
        if present.len() < 2 {
            continue;
        }
        present.sort_by(|a, b| a.1.total_cmp(&b.1));
        let mut dropped: Vec<f64> = Vec::new();
        // Resolve conflicts: closest pair first, the weaker line goes.
        loop {
            let closest = present
                .windows(2)
                .enumerate()
                .map(|(k, w)| (w[1].1 - w[0].1, k))
                .filter(|(gap, _)| *gap < min_w)
                .min_by(|a, b| a.0.total_cmp(&b.0));
            let Some((_, k)) = closest else { break };
            let weaker = if present[k].0.strength() < present[k + 1].0.strength() { k } else { k + 1 };
            dropped.push(present.remove(weaker).1);
        }
        let lanes: Vec<(usize, f64, f64)> = present
            .windows(2)
            .enumerate()
            .filter(|(_, w)| w[1].1 - w[0].1 <= max_w)
            .map(|(k, w)| (k, w[0].1, w[1].1))
            .collect();
        let Some(home) = lanes
            .iter()
            .position(|&(_, r, l)| r <= 0.0 && 0.0 < l)
            .or_else(|| (0..lanes.len()).min_by(|&a, &b| mid_abs(&lanes[a]).total_cmp(&mid_abs(&lanes[b]))))
        else {
            continue;
        };
        let station_m = (slice as f64 + 0.5) * options.slice_m;
        for (idx, &(k, d_right, d_left)) in lanes.iter().enumerate() {
            let (right, left) = (present[k].0, present[k + 1].0);
            let (Some(pr), Some(pl)) = (right.at(slice), left.at(slice)) else { continue };
            let slope = 0.5 * (pr.slope + pl.slope);
            let width_m = (d_left - d_right) / (1.0 + slope * slope).sqrt();
            let extra = dropped
                .iter()
                .any(|&d| d > d_right + options.extra_line_margin_m && d < d_left - options.extra_line_margin_m);
            let missing = pr.gap_m > options.missing_gap_m || pl.gap_m > options.missing_gap_m;
            let point = |d: f64, z: f64| {
                let (xy, _) = station.point_at(station_m, d);
                [xy.x, xy.y, z]
            };
            out.push(LaneSample {
                slice,
                station_m,
                lane: idx as i32 - home as i32,
                width_m,
                measured: pr.measured && pl.measured,
                left_m: point(d_left, pl.z_m),
                right_m: point(d_right, pr.z_m),
                left_line: left.id,
                right_line: right.id,
                narrow: width_m < options.narrow_threshold_m,
                ambiguous: extra || missing,
            });
        }
    }
    out
}

fn mid_abs(lane: &(usize, f64, f64)) -> f64 {
    (0.5 * (lane.1 + lane.2)).abs()
}
