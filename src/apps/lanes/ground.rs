//! One tile's road surface: ground segmentation on a station/offset grid, intensity normalised
//! by the tile's own asphalt (range, then incidence), marking points and their per-slice clusters.

use glam::DVec3;
use rayon::prelude::*;

use super::LaneOptions;

/// A return near the road, with its station frame coordinates and viewing geometry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoadPoint {
    /// Index of the point in the LiDAR's files (read in order), 0-based.
    pub source_index: u64,
    pub position_m: DVec3,
    pub gps_time_s: f64,
    pub station_m: f64,
    pub offset_m: f64,
    pub range_m: f32,
    /// Cosine of the angle between the beam and the vertical (the road's normal when level).
    pub cos_incidence: f32,
    pub intensity: u16,
}

/// A marking point found in a tile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MarkingPoint {
    pub point: RoadPoint,
    /// Intensity over the tile's asphalt at the same range and incidence.
    pub normalized_intensity: f32,
}

/// Marking points of one slice that touch each other across the road.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SliceCluster {
    /// Global slice index (station / slice length, floored).
    pub slice: i64,
    pub count: u32,
    pub mean_station_m: f64,
    /// Middle of the cluster's offset span, metres.
    pub mean_offset_m: f64,
    pub mean_z_m: f64,
    pub mean_normalized: f64,
    pub offset_span_m: [f64; 2],
}

/// What a tile gives.
#[derive(Debug, Clone, Default)]
pub struct TileResult {
    pub points: usize,
    pub ground_points: usize,
    pub markings: Vec<MarkingPoint>,
    pub clusters: Vec<SliceCluster>,
}

/// Ground grid cell and fine (object footprint) cell, metres.
const CELL_M: f64 = 1.0;
const FINE_M: f64 = 0.25;
/// A fine cell reaching this far above the ground holds an object (cone, wheel, post), metres.
const OBJECT_HEIGHT_M: f64 = 0.25;
/// Marking points more than this apart across the road belong to different clusters, metres
/// (the stripes of a double line are merged after, see [`merge_double_lines`]).
const CLUSTER_GAP_M: f64 = 0.12;
/// Wider clusters are blobs (arrows, cone bases), not lines, metres.
const MAX_CLUSTER_WIDTH_M: f64 = 0.6;
/// Fewest samples in a normalisation bin.
const MIN_BIN_SAMPLES: usize = 30;

fn median(values: &mut [f32]) -> Option<f32> {
    if values.is_empty() {
        return None;
    }
    let mid = values.len() / 2;
    let (_, m, _) = values.select_nth_unstable_by(mid, f32::total_cmp);
    Some(*m)
}

/// Process the points of the tile starting at station `s0_m`.
pub fn process_tile(points: &[RoadPoint], s0_m: f64, options: &LaneOptions) -> TileResult {
    let ground = ground_mask(points, s0_m, options);
    let ground_idx: Vec<usize> = (0..points.len()).filter(|&i| ground[i]).collect();
    // The asphalt reference: the ground of the lane the platform drives (at every range, grass or
    // gravel beyond the road may outnumber it); then the road surface is the ground whose
    // neighbourhood reads as asphalt.
    let mut reference: Vec<usize> =
        ground_idx.iter().copied().filter(|&i| points[i].offset_m.abs() <= REFERENCE_BAND_M).collect();
    if reference.len() < MIN_BIN_SAMPLES {
        reference = ground_idx.clone();
    }
    let all = normalize(points, &ground_idx, &reference, options);
    let road = road_cells(points, &ground_idx, &all, s0_m, options);
    let (ground_idx, normalized): (Vec<usize>, Vec<f32>) =
        ground_idx.iter().zip(&all).filter(|(&i, _)| road(&points[i])).map(|(&i, &n)| (i, n)).unzip();
    let (clusters, kept) = slice_clusters(points, &ground_idx, &normalized, options);
    let mut markings: Vec<MarkingPoint> = kept
        .into_iter()
        .map(|k| MarkingPoint { point: points[ground_idx[k]], normalized_intensity: normalized[k] })
        .collect();
    markings.sort_by_key(|m| m.point.source_index);
    TileResult { points: points.len(), ground_points: ground_idx.len(), markings, clusters }
}

/// Road surface: within `ground_tolerance_m` of the median of the lowest points of the 5 x 5 cells
/// around, and not in a fine cell that holds something taller than [`OBJECT_HEIGHT_M`].
fn ground_mask(points: &[RoadPoint], s0_m: f64, options: &LaneOptions) -> Vec<bool> {
    let ns = (options.tile_length_m / CELL_M).ceil() as i64 + 1;
    let nd = (2.0 * options.max_offset_m / CELL_M).ceil() as i64 + 1;
    let cell = |p: &RoadPoint| {
        let a = (((p.station_m - s0_m) / CELL_M).floor() as i64).clamp(0, ns - 1);
        let b = (((p.offset_m + options.max_offset_m) / CELL_M).floor() as i64).clamp(0, nd - 1);
        (a * nd + b) as usize
    };
    let mut lowest = vec![f64::INFINITY; (ns * nd) as usize];
    for p in points {
        let c = cell(p);
        lowest[c] = lowest[c].min(p.position_m.z);
    }
    let ground_z: Vec<f64> = (0..ns * nd)
        .into_par_iter()
        .map(|c| {
            let (a, b) = (c / nd, c % nd);
            let mut near: Vec<f32> = Vec::with_capacity(25);
            for da in -2..=2 {
                for db in -2..=2 {
                    let (x, y) = (a + da, b + db);
                    if x >= 0 && x < ns && y >= 0 && y < nd && lowest[(x * nd + y) as usize].is_finite() {
                        near.push(lowest[(x * nd + y) as usize] as f32);
                    }
                }
            }
            median(&mut near).map_or(f64::NAN, f64::from)
        })
        .collect();
    let fine_per_m = (1.0 / FINE_M).round() as i64;
    let nfs = ns * fine_per_m;
    let nfd = nd * fine_per_m;
    let fine = |p: &RoadPoint| {
        let a = (((p.station_m - s0_m) / FINE_M).floor() as i64).clamp(0, nfs - 1);
        let b = (((p.offset_m + options.max_offset_m) / FINE_M).floor() as i64).clamp(0, nfd - 1);
        (a * nfd + b) as usize
    };
    let mut highest = vec![f64::NEG_INFINITY; (nfs * nfd) as usize];
    for p in points {
        let f = fine(p);
        highest[f] = highest[f].max(p.position_m.z);
    }
    points
        .iter()
        .map(|p| {
            let g = ground_z[cell(p)];
            g.is_finite()
                && (p.position_m.z - g).abs() <= options.ground_tolerance_m
                && highest[fine(p)] <= g + OBJECT_HEIGHT_M
        })
        .collect()
}

/// A ground cell (1 m) is road surface when the median normalised intensity of the ground points
/// of the cells within 2 m across the road is at most [`ROAD_MEDIAN_MAX`] (markings cover well under
/// half of a 5 m band; grass, soil and gravel read several times brighter than asphalt).
fn road_cells<'a>(
    points: &'a [RoadPoint],
    ground_idx: &[usize],
    normalized: &[f32],
    s0_m: f64,
    options: &'a LaneOptions,
) -> impl Fn(&RoadPoint) -> bool + 'a {
    let ns = (options.tile_length_m / CELL_M).ceil() as i64 + 1;
    let nd = (2.0 * options.max_offset_m / CELL_M).ceil() as i64 + 1;
    let cell = move |p: &RoadPoint| {
        let a = (((p.station_m - s0_m) / CELL_M).floor() as i64).clamp(0, ns - 1);
        let b = (((p.offset_m + options.max_offset_m) / CELL_M).floor() as i64).clamp(0, nd - 1);
        (a, b)
    };
    let mut values: Vec<Vec<f32>> = vec![Vec::new(); (ns * nd) as usize];
    for (k, &i) in ground_idx.iter().enumerate() {
        let (a, b) = cell(&points[i]);
        values[(a * nd + b) as usize].push(normalized[k]);
    }
    let road: Vec<bool> = (0..ns * nd)
        .into_par_iter()
        .map(|c| {
            let (a, b) = (c / nd, c % nd);
            let mut band: Vec<f32> = Vec::new();
            for db in -2..=2 {
                if (0..nd).contains(&(b + db)) {
                    band.extend_from_slice(&values[(a * nd + b + db) as usize]);
                }
            }
            !values[c as usize].is_empty() && median(&mut band).is_some_and(|m| m <= ROAD_MEDIAN_MAX)
        })
        .collect();
    move |p: &RoadPoint| {
        let (a, b) = cell(p);
        road[(a * nd + b) as usize]
    }
}

/// See [`road_cells`].
const ROAD_MEDIAN_MAX: f32 = 1.6;
/// Ground within this offset of the trajectory is the asphalt reference, metres.
const REFERENCE_BAND_M: f64 = 3.0;

/// Normalised intensity of the ground points `ground_idx`: divided by the median of the reference
/// points at the same range (0.5 m bins, linear between bin centres), then by the median of that
/// ratio at the same incidence (0.05 bins in cosine). Markings are a small part of the reference
/// (the driven lane), so medians are asphalt.
fn normalize(points: &[RoadPoint], ground_idx: &[usize], reference: &[usize], options: &LaneOptions) -> Vec<f32> {
    const RANGE_BIN_M: f64 = 0.5;
    const COS_BIN: f64 = 0.05;
    let n_range = (options.max_range_m / RANGE_BIN_M).ceil() as usize + 1;
    let mut by_range: Vec<Vec<f32>> = vec![Vec::new(); n_range];
    for &i in reference {
        let b = ((f64::from(points[i].range_m) / RANGE_BIN_M) as usize).min(n_range - 1);
        by_range[b].push(f32::from(points[i].intensity));
    }
    let mut all: Vec<f32> = reference.iter().map(|&i| f32::from(points[i].intensity)).collect();
    let tile_median = median(&mut all).unwrap_or(1.0).max(1.0);
    let centres: Vec<(f64, f32)> = by_range
        .iter_mut()
        .enumerate()
        .filter(|(_, v)| v.len() >= MIN_BIN_SAMPLES)
        .filter_map(|(b, v)| median(v).map(|m| ((b as f64 + 0.5) * RANGE_BIN_M, m.max(1.0))))
        .collect();
    let baseline = |r: f64| -> f32 {
        let k = centres.partition_point(|c| c.0 <= r);
        match (k.checked_sub(1).map(|j| centres[j]), centres.get(k)) {
            (Some(a), Some(b)) => a.1 + (b.1 - a.1) * ((r - a.0) / (b.0 - a.0)) as f32,
            (Some(a), None) => a.1,
            (None, Some(b)) => b.1,
            (None, None) => tile_median,
        }
    };
    let ratio = |i: usize| f32::from(points[i].intensity) / baseline(f64::from(points[i].range_m));
    let n_cos = (1.0 / COS_BIN).ceil() as usize + 1;
    let cos_bin = |i: usize| ((f64::from(points[i].cos_incidence) / COS_BIN) as usize).min(n_cos - 1);
    let mut by_cos: Vec<Vec<f32>> = vec![Vec::new(); n_cos];
    for &i in reference {
        by_cos[cos_bin(i)].push(ratio(i));
    }
    let cos_median: Vec<f32> = by_cos
        .iter_mut()
        .map(|v| if v.len() >= MIN_BIN_SAMPLES { median(v).unwrap_or(1.0).max(1e-3) } else { 1.0 })
        .collect();
    ground_idx.iter().map(|&i| ratio(i) / cos_median[cos_bin(i)]).collect()
}

/// Road surface must lie this close beside a cluster on both sides: paint between asphalt, not
/// the bright fringe where the road meets grass, metres.
const SIDE_WINDOW_M: f64 = 0.35;

/// Clusters of marking points per slice (sorted by slice, then offset), each with road surface on
/// both sides, and the indices (into `road_idx`) of the marking points they hold.
fn slice_clusters(
    points: &[RoadPoint],
    road_idx: &[usize],
    normalized: &[f32],
    options: &LaneOptions,
) -> (Vec<SliceCluster>, Vec<usize>) {
    let slice_of = |i: usize| (points[i].station_m / options.slice_m).floor() as i64;
    let mut order: Vec<usize> = (0..road_idx.len()).collect();
    order.sort_by(|&a, &b| {
        let (pa, pb) = (&points[road_idx[a]], &points[road_idx[b]]);
        (slice_of(road_idx[a]), pa.offset_m, pa.source_index)
            .partial_cmp(&(slice_of(road_idx[b]), pb.offset_m, pb.source_index))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let is_marking = |k: usize| f64::from(normalized[k]) >= options.marking_threshold;
    let offset = |k: usize| points[road_idx[k]].offset_m;
    let (mut clusters, mut kept) = (Vec::new(), Vec::new());
    let mut start = 0;
    while start < order.len() {
        let slice = slice_of(road_idx[order[start]]);
        let end = start + order[start..].iter().take_while(|&&k| slice_of(road_idx[k]) == slice).count();
        let group = &order[start..end];
        let marks: Vec<usize> = (0..group.len()).filter(|&g| is_marking(group[g])).collect();
        let mut a = 0;
        while a < marks.len() {
            let mut b = a;
            while b + 1 < marks.len() && offset(group[marks[b + 1]]) - offset(group[marks[b]]) <= CLUSTER_GAP_M {
                b += 1;
            }
            let (lo, hi) = (offset(group[marks[a]]), offset(group[marks[b]]));
            let beside = |range: &mut dyn Iterator<Item = usize>, limit: &dyn Fn(f64) -> bool| {
                range.map(|g| group[g]).take_while(|&k| limit(offset(k))).any(|k| !is_marking(k))
            };
            let left = beside(&mut (0..marks[a]).rev(), &|d| d >= lo - SIDE_WINDOW_M);
            let right = beside(&mut (marks[b] + 1..group.len()), &|d| d <= hi + SIDE_WINDOW_M);
            if hi - lo <= MAX_CLUSTER_WIDTH_M && left && right {
                let members: Vec<usize> = marks[a..=b].iter().map(|&g| group[g]).collect();
                let n = members.len() as f64;
                let mean = |f: &dyn Fn(usize) -> f64| members.iter().map(|&k| f(k)).sum::<f64>() / n;
                clusters.push(SliceCluster {
                    slice,
                    count: members.len() as u32,
                    mean_station_m: mean(&|k| points[road_idx[k]].station_m),
                    // The middle of the painted span: a double line's middle whatever the number of
                    // points on each stripe.
                    mean_offset_m: 0.5 * (lo + hi),
                    mean_z_m: mean(&|k| points[road_idx[k]].position_m.z),
                    mean_normalized: mean(&|k| f64::from(normalized[k])),
                    offset_span_m: [lo, hi],
                });
                kept.extend(members);
            }
            a = b + 1;
        }
        start = end;
    }
    (merge_double_lines(clusters), kept)
}

/// Clusters of one slice at most this far apart (edge to edge) whose paint reads alike are the
/// stripes of one double line, metres.
const DOUBLE_GAP_M: f64 = 0.3;
/// ... when their mean normalised intensities differ by less than this factor (old faded paint
/// beside a new temporary line does not qualify).
const DOUBLE_INTENSITY_RATIO: f64 = 1.5;

/// Merge the two stripes of double lines into one cluster at the middle of their span.
fn merge_double_lines(clusters: Vec<SliceCluster>) -> Vec<SliceCluster> {
    let mut out: Vec<SliceCluster> = Vec::with_capacity(clusters.len());
    for c in clusters {
        if let Some(last) = out.last_mut() {
            let ratio =
                last.mean_normalized.max(c.mean_normalized) / last.mean_normalized.min(c.mean_normalized).max(1e-6);
            let span = c.offset_span_m[1] - last.offset_span_m[0];
            if last.slice == c.slice
                && c.offset_span_m[0] - last.offset_span_m[1] <= DOUBLE_GAP_M
                && ratio < DOUBLE_INTENSITY_RATIO
                && span <= MAX_CLUSTER_WIDTH_M
            {
                let (n1, n2) = (f64::from(last.count), f64::from(c.count));
                let w = |a: f64, b: f64| (a * n1 + b * n2) / (n1 + n2);
                *last = SliceCluster {
                    slice: c.slice,
                    count: last.count + c.count,
                    mean_station_m: w(last.mean_station_m, c.mean_station_m),
                    mean_offset_m: 0.5 * (last.offset_span_m[0] + c.offset_span_m[1]),
                    mean_z_m: w(last.mean_z_m, c.mean_z_m),
                    mean_normalized: w(last.mean_normalized, c.mean_normalized),
                    offset_span_m: [last.offset_span_m[0], c.offset_span_m[1]],
                };
                continue;
            }
        }
        out.push(c);
    }
    out
}
