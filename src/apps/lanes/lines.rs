//! Marking lines: slice clusters chained along the road (dashes and occlusion gaps bridged), then a
//! profile per slice: offset, height and direction from a local fit, measured or interpolated.

use serde::Serialize;

use super::ground::SliceCluster;
use super::LaneOptions;

/// Fewest observations and shortest extent of a line, metres.
const MIN_OBSERVATIONS: usize = 8;
const MIN_EXTENT_M: f64 = 2.0;
/// Association gate: a cluster joins a line predicted this close (plus 1 cm per metre of gap), metres.
const GATE_M: f64 = 0.25;
/// Observations of a line within this station distance are fitted together, metres.
const FIT_HALF_WINDOW_M: f64 = 1.0;
/// A slice is measured when an observation lies this close in station, metres.
const MEASURED_WITHIN_M: f64 = 0.5;
/// The prediction fits the last observations over this station length, metres.
const PREDICT_WINDOW_M: f64 = 6.0;

/// One slice of a line's profile.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ProfileSample {
    pub offset_m: f64,
    pub z_m: f64,
    /// d(offset)/d(station).
    pub slope: f64,
    pub measured: bool,
    /// Length of the unobserved run this sample lies in (0 when measured), metres.
    pub gap_m: f64,
}

/// A chained marking line.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MarkingLine {
    pub id: u32,
    pub first_slice: i64,
    /// One sample per slice from `first_slice`.
    pub profile: Vec<ProfileSample>,
    pub observations: usize,
    /// Mean normalised intensity of its marking points.
    pub mean_normalized: f64,
    /// Fraction of its slices that are measured.
    pub coverage: f64,
}

impl MarkingLine {
    pub fn last_slice(&self) -> i64 {
        self.first_slice + self.profile.len() as i64 - 1
    }

    /// The sample at a global slice, when the line spans it.
    pub fn at(&self, slice: i64) -> Option<&ProfileSample> {
        usize::try_from(slice - self.first_slice).ok().and_then(|k| self.profile.get(k))
    }

    /// How strongly it claims to be a lane boundary: bright paint, seen along most of it.
    pub fn strength(&self) -> f64 {
        self.mean_normalized * (0.5 + 0.5 * self.coverage)
    }
}

struct Track {
    obs: Vec<SliceCluster>,
}

impl Track {
    fn last(&self) -> &SliceCluster {
        &self.obs[self.obs.len() - 1]
    }

    /// Offset predicted at `station_m` from a weighted line fit of the recent observations.
    fn predict(&self, station_m: f64) -> f64 {
        let last_s = self.last().mean_station_m;
        let recent: Vec<&SliceCluster> =
            self.obs.iter().rev().take_while(|o| last_s - o.mean_station_m <= PREDICT_WINDOW_M).collect();
        match fit(&recent, last_s) {
            Some((a, b, _)) => a + b * (station_m - last_s),
            None => self.last().mean_offset_m,
        }
    }
}

/// Weighted least squares `offset = a + b (s - s_ref)`, with the mean height; None when the
/// observations span under 0.3 m (slope undefined).
fn fit(obs: &[&SliceCluster], s_ref: f64) -> Option<(f64, f64, f64)> {
    let (mut w, mut sx, mut sy, mut sxx, mut sxy, mut sz) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for o in obs {
        let (x, y, k) = (o.mean_station_m - s_ref, o.mean_offset_m, f64::from(o.count));
        w += k;
        sx += k * x;
        sy += k * y;
        sxx += k * x * x;
        sxy += k * x * y;
        sz += k * o.mean_z_m;
        lo = lo.min(x);
        hi = hi.max(x);
    }
    if w <= 0.0 || hi - lo < 0.3 {
        return None;
    }
    let det = w * sxx - sx * sx;
    let b = if det.abs() > 1e-12 { (w * sxy - sx * sy) / det } else { 0.0 };
    let a = (sy - b * sx) / w;
    Some((a, b, sz / w))
}

/// Chain the clusters (sorted by slice, then offset) into lines.
pub fn chain_lines(clusters: &[SliceCluster], options: &LaneOptions) -> Vec<MarkingLine> {
    let mut active: Vec<Track> = Vec::new();
    let mut done: Vec<Track> = Vec::new();
    let mut i = 0;
    while i < clusters.len() {
        let slice = clusters[i].slice;
        let j = i + clusters[i..].iter().take_while(|c| c.slice == slice).count();
        let group = &clusters[i..j];
        let station_m = (slice as f64 + 0.5) * options.slice_m;
        let (keep, retired): (Vec<Track>, Vec<Track>) = std::mem::take(&mut active)
            .into_iter()
            .partition(|t| station_m - t.last().mean_station_m <= options.max_chain_gap_m);
        active = keep;
        done.extend(retired);
        let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
        for (ti, t) in active.iter().enumerate() {
            let gap = station_m - t.last().mean_station_m;
            let pred = t.predict(station_m);
            for (ci, c) in group.iter().enumerate() {
                let dist = (c.mean_offset_m - pred).abs();
                if dist <= GATE_M + 0.01 * gap.max(0.0) {
                    pairs.push((dist, ti, ci));
                }
            }
        }
        pairs.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
        let (mut track_used, mut cluster_used) = (vec![false; active.len()], vec![false; group.len()]);
        for (_, ti, ci) in pairs {
            if !track_used[ti] && !cluster_used[ci] {
                track_used[ti] = true;
                cluster_used[ci] = true;
                active[ti].obs.push(group[ci]);
            }
        }
        for (ci, c) in group.iter().enumerate() {
            if !cluster_used[ci] {
                active.push(Track { obs: vec![*c] });
            }
        }
        i = j;
    }
    done.extend(active);
    let mut lines: Vec<MarkingLine> = done
        .into_iter()
        .filter(|t| {
            t.obs.len() >= MIN_OBSERVATIONS && t.last().mean_station_m - t.obs[0].mean_station_m >= MIN_EXTENT_M
        })
        .map(|t| profile(&t.obs, options))
        .collect();
    lines.sort_by(|a, b| {
        (a.first_slice, a.profile[0].offset_m)
            .partial_cmp(&(b.first_slice, b.profile[0].offset_m))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    for (k, l) in lines.iter_mut().enumerate() {
        l.id = k as u32;
    }
    lines
}

/// The per-slice profile of a chained line (observations sorted by slice).
fn profile(obs: &[SliceCluster], options: &LaneOptions) -> MarkingLine {
    let first_slice = obs[0].slice;
    let last_slice = obs[obs.len() - 1].slice;
    let n = (last_slice - first_slice + 1) as usize;
    let mut fitted: Vec<Option<(f64, f64, f64, bool)>> = vec![None; n];
    let (mut lo, mut hi) = (0usize, 0usize);
    for (k, slot) in fitted.iter_mut().enumerate() {
        let s = (first_slice + k as i64) as f64 * options.slice_m + 0.5 * options.slice_m;
        while lo < obs.len() && obs[lo].mean_station_m < s - FIT_HALF_WINDOW_M {
            lo += 1;
        }
        while hi < obs.len() && obs[hi].mean_station_m <= s + FIT_HALF_WINDOW_M {
            hi += 1;
        }
        if lo >= hi {
            continue;
        }
        let window: Vec<&SliceCluster> = obs[lo..hi].iter().collect();
        let measured = window.iter().any(|o| (o.mean_station_m - s).abs() <= MEASURED_WITHIN_M);
        let (offset, slope, z) = fit(&window, s).unwrap_or_else(|| {
            let w: f64 = window.iter().map(|o| f64::from(o.count)).sum();
            let mean = |f: fn(&SliceCluster) -> f64| window.iter().map(|o| f(o) * f64::from(o.count)).sum::<f64>() / w;
            (mean(|o| o.mean_offset_m), 0.0, mean(|o| o.mean_z_m))
        });
        *slot = Some((offset, z, slope, measured));
    }
    // Interpolate across slices without a fit (gaps between dashes, occlusions, missing paint).
    let mut profile = Vec::with_capacity(n);
    let known: Vec<usize> = (0..n).filter(|&k| fitted[k].is_some()).collect();
    for k in 0..n {
        let sample = match fitted[k] {
            Some((offset_m, z_m, slope, measured)) => ProfileSample {
                offset_m,
                z_m,
                slope,
                measured,
                gap_m: if measured { 0.0 } else { 2.0 * FIT_HALF_WINDOW_M },
            },
            None => {
                let after = known.partition_point(|&x| x < k);
                let (a, b) = (known[after - 1], known[after]);
                let (fa, fb) = (fitted[a].unwrap_or_default(), fitted[b].unwrap_or_default());
                let f = (k - a) as f64 / (b - a) as f64;
                let lerp = |x: f64, y: f64| x + (y - x) * f;
                ProfileSample {
                    offset_m: lerp(fa.0, fb.0),
                    z_m: lerp(fa.1, fb.1),
                    slope: (fb.0 - fa.0) / ((b - a) as f64 * options.slice_m),
                    measured: false,
                    gap_m: (b - a) as f64 * options.slice_m + 2.0 * FIT_HALF_WINDOW_M,
                }
            }
        };
        profile.push(sample);
    }
    let weight: f64 = obs.iter().map(|o| f64::from(o.count)).sum();
    let mean_normalized = obs.iter().map(|o| o.mean_normalized * f64::from(o.count)).sum::<f64>() / weight.max(1.0);
    let coverage = profile.iter().filter(|p| p.measured).count() as f64 / n as f64;
    MarkingLine { id: 0, first_slice, profile, observations: obs.len(), mean_normalized, coverage }
}
