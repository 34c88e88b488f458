//! Exact truth of the lanes scenario: marking polylines, lane width every 20 cm along each lane,
//! and the true narrow and ambiguous stretches, all in the mapping frame.

use serde::{Deserialize, Serialize};

use super::lanes_layout::{paint_lines, LanesConfig, DRIVE_OFFSET_M};
use super::lanes_road::{PaintLine, RoadAlignment};

/// Truth sampling step along the road, metres.
pub const SAMPLE_STEP_M: f64 = 0.2;
/// 11 ft, the default narrow-lane threshold, metres.
pub const ELEVEN_FT_M: f64 = 11.0 * 0.3048;
/// An unpainted run of a lane boundary longer than this is a missing stretch (a dash gap is 9 m).
pub const MISSING_RUN_M: f64 = 12.0;
/// Old paint inside a lane makes it ambiguous when at least this far from both boundaries, metres.
pub const EXTRA_LINE_MARGIN_M: f64 = 0.3;

/// One painted line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TruthMarking {
    pub id: u32,
    pub role: String,
    /// False for old paint left beside the temporary lines.
    pub is_boundary: bool,
    /// Road stations where the line exists, metres.
    pub station_range_m: [f64; 2],
    /// The marking's middle every [`SAMPLE_STEP_M`] (mapping frame, z = 0), metres.
    pub polyline_m: Vec<[f64; 3]>,
    /// Station runs that carry paint (dashes, minus wear gaps), metres.
    pub painted_runs_m: Vec<[f64; 2]>,
}

/// One lane sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TruthLaneSample {
    /// Road station, metres.
    pub station_m: f64,
    /// Distance between the middles of the two bounding markings, metres.
    pub width_m: f64,
    /// Middle of the left and right bounding marking (mapping frame), metres.
    pub left_m: [f64; 3],
    pub right_m: [f64; 3],
    pub narrow: bool,
    pub ambiguous: bool,
}

impl TruthLaneSample {
    /// The lane's centre point.
    pub fn center_m(&self) -> [f64; 3] {
        [0, 1, 2].map(|i| 0.5 * (self.left_m[i] + self.right_m[i]))
    }
}

/// One lane: id 0 is the lane the car drives, negative to its right, positive to its left.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TruthLane {
    pub lane: i32,
    pub samples: Vec<TruthLaneSample>,
}

/// A true narrow or ambiguous stretch of one lane.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TruthStretch {
    pub lane: i32,
    /// "narrow_lane" or "ambiguous_marking".
    pub kind: String,
    /// Road stations, metres.
    pub station_m: [f64; 2],
    pub length_m: f64,
}

/// `ground_truth/lanes_truth.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LanesTruth {
    pub config: LanesConfig,
    pub narrow_threshold_m: f64,
    pub sample_step_m: f64,
    pub markings: Vec<TruthMarking>,
    pub lanes: Vec<TruthLane>,
    pub stretches: Vec<TruthStretch>,
}

fn stations(range: [f64; 2]) -> impl Iterator<Item = f64> {
    let n = ((range[1] - range[0]) / SAMPLE_STEP_M).floor().max(0.0) as usize;
    (0..=n).map(move |k| range[0] + k as f64 * SAMPLE_STEP_M)
}

/// Runs of consecutive stations where `flag` holds: [first, last + step].
fn runs(samples: impl Iterator<Item = (f64, bool)>) -> Vec<[f64; 2]> {
    let mut out: Vec<[f64; 2]> = Vec::new();
    let mut open: Option<f64> = None;
    let mut last = 0.0;
    for (s, flag) in samples {
        match (flag, open) {
            (true, None) => open = Some(s),
            (false, Some(start)) => {
                out.push([start, s]);
                open = None;
            }
            _ => {}
        }
        last = s;
    }
    if let Some(start) = open {
        out.push([start, last + SAMPLE_STEP_M]);
    }
    out
}

fn point(road: &RoadAlignment, s: f64, d: f64) -> [f64; 3] {
    road.world_from_road(s, d).to_array()
}

/// Unpainted runs of a line longer than [`MISSING_RUN_M`].
fn missing_runs(line: &PaintLine) -> Vec<[f64; 2]> {
    runs(stations(line.s_range_m).map(|s| (s, line.paint_along(s).is_none())))
        .into_iter()
        .filter(|r| r[1] - r[0] > MISSING_RUN_M)
        .collect()
}

/// The truth of a layout.
pub fn lanes_truth(cfg: &LanesConfig) -> LanesTruth {
    let road = cfg.alignment();
    let lines = paint_lines(cfg);
    let markings = lines
        .iter()
        .map(|l| TruthMarking {
            id: l.id,
            role: l.role.to_string(),
            is_boundary: l.is_boundary,
            station_range_m: l.s_range_m,
            polyline_m: stations(l.s_range_m).map(|s| point(&road, s, l.offset_at(s))).collect(),
            painted_runs_m: runs(stations(l.s_range_m).map(|s| (s, l.paint_along(s).is_some()))),
        })
        .collect();
    let missing: Vec<Vec<[f64; 2]>> = lines.iter().map(missing_runs).collect();
    let mut lanes: Vec<TruthLane> = Vec::new();
    for s in stations([0.0, cfg.length_m]) {
        // Boundaries at s, right to left; a line ending where the next starts is one boundary.
        let mut bounds: Vec<(f64, usize)> = lines
            .iter()
            .enumerate()
            .filter(|(_, l)| l.is_boundary && s >= l.s_range_m[0] && s <= l.s_range_m[1])
            .map(|(i, l)| (l.offset_at(s), i))
            .collect();
        bounds.sort_by(|a, b| a.0.total_cmp(&b.0));
        bounds.dedup_by(|b, a| (b.0 - a.0).abs() < 0.05);
        let Some(drive) = bounds.windows(2).position(|w| w[0].0 < DRIVE_OFFSET_M && DRIVE_OFFSET_M < w[1].0) else {
            continue;
        };
        for (k, w) in bounds.windows(2).enumerate() {
            let ((d_right, i_right), (d_left, i_left)) = (w[0], w[1]);
            let lane = k as i32 - drive as i32;
            // Width between the middles, perpendicular to the (tapering) lines.
            let slope = 0.5 * (slope_at(&lines[i_right], s) + slope_at(&lines[i_left], s));
            let width_m = (d_left - d_right) / (1.0 + slope * slope).sqrt();
            let extra = lines.iter().any(|l| {
                !l.is_boundary && s >= l.s_range_m[0] && s <= l.s_range_m[1] && {
                    let d = l.offset_at(s);
                    d > d_right + EXTRA_LINE_MARGIN_M && d < d_left - EXTRA_LINE_MARGIN_M
                }
            });
            let gone = [i_right, i_left].iter().any(|&i| missing[i].iter().any(|r| s >= r[0] && s <= r[1]));
            let sample = TruthLaneSample {
                station_m: s,
                width_m,
                left_m: point(&road, s, d_left),
                right_m: point(&road, s, d_right),
                narrow: width_m < ELEVEN_FT_M,
                ambiguous: extra || gone,
            };
            match lanes.iter_mut().find(|l| l.lane == lane) {
                Some(l) => l.samples.push(sample),
                None => lanes.push(TruthLane { lane, samples: vec![sample] }),
            }
        }
    }
    lanes.sort_by_key(|l| l.lane);
    let mut stretches = Vec::new();
    for lane in &lanes {
        for (kind, pick) in [("narrow_lane", 0), ("ambiguous_marking", 1)] {
            let flags = lane.samples.iter().map(|x| (x.station_m, if pick == 0 { x.narrow } else { x.ambiguous }));
            for r in runs(flags) {
                stretches.push(TruthStretch {
                    lane: lane.lane,
                    kind: kind.into(),
                    station_m: r,
                    length_m: r[1] - r[0],
                });
            }
        }
    }
    LanesTruth {
        config: *cfg,
        narrow_threshold_m: ELEVEN_FT_M,
        sample_step_m: SAMPLE_STEP_M,
        markings,
        lanes,
        stretches,
    }
}

fn slope_at(line: &PaintLine, s: f64) -> f64 {
    let h = 0.01;
    (line.offset_at(s + h) - line.offset_at(s - h)) / (2.0 * h)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn widths_taper_into_the_work_zone_and_outer_lanes_are_wide_outside() {
        let cfg = LanesConfig::with_length(400.0);
        let truth = lanes_truth(&cfg);
        assert_eq!(truth.lanes.iter().map(|l| l.lane).collect::<Vec<_>>(), vec![-1, 0, 1, 2]);
        let [wz0, wz1] = cfg.work_zone_m();
        for lane in &truth.lanes {
            for x in &lane.samples {
                if x.station_m < wz0 || x.station_m > wz1 {
                    assert!(x.width_m >= ELEVEN_FT_M, "lane {} at {} is {}", lane.lane, x.station_m, x.width_m);
                }
                if x.station_m > wz0 + 30.0 && x.station_m < wz1 - 30.0 {
                    assert!(x.narrow && x.width_m < 3.11, "lane {} at {}", lane.lane, x.station_m);
                }
            }
        }
        // The inner lane crosses 11 ft (3.3528 m) 8.83 m into the 3.5 -> 3.0 m taper.
        let inner = truth.stretches.iter().find(|s| s.lane == 0 && s.kind == "narrow_lane").unwrap();
        let expected = wz0 + 30.0 * (3.5 - ELEVEN_FT_M) / 0.5;
        assert!((inner.station_m[0] - expected).abs() <= SAMPLE_STEP_M, "{inner:?} vs {expected}");
        // The missing edge and the missing dash are ambiguous stretches of the right lanes.
        let edge = cfg.missing_edge_m();
        assert!(truth
            .stretches
            .iter()
            .any(|s| s.lane == -1 && s.kind == "ambiguous_marking" && (s.station_m[0] - edge[0]).abs() < 0.5));
    }
}
