//! Chunk-independent occluders for colorization: a time-ordered buffer of binned chunks from which
//! each image's depth map is built once, from every point scanned within a window of its time.

use std::borrow::Cow;
use std::collections::{BTreeMap, VecDeque};
use std::sync::OnceLock;

use glam::DVec3;
use rayon::prelude::*;

use super::colorize_normal_grid::{NormalGrid, NORMAL_WINDOW_S};
use super::depth_map::{BinnedPoints, ImageView};
use super::point_bins::PointBin;
use super::visibility::ViewDepth;
use crate::gpu::GpuContext;
use crate::io::PointChunk;
use crate::kernels::project_points::{ProjectPointsPipeline, ProjectedPoint};
use crate::Result;

/// Bins narrowed to a time window keep this much more on either side, seconds: far above the
/// rounding of `t - t_image` (~1e-10 s for GPS times), so no point the exact test keeps is cut.
pub const NARROWING_MARGIN_S: f64 = 1e-3;

/// Projection code given to buffered points outside an image's occluder window (not splatted).
const OUTSIDE_WINDOW_CODE: u32 = u32::MAX;

/// One read chunk as occluder context: its points binned, their times in the same order.
#[derive(Debug)]
pub struct BufferedChunk {
    pub binned: BinnedPoints,
    /// GPS times in `binned` order (None: the input has none).
    pub times_s: Option<Vec<f64>>,
    /// Earliest and latest finite time.
    pub span_s: Option<(f64, f64)>,
    /// Per bin: whether its times ascend (time-ordered input; NaN breaks it), so a time window is
    /// one contiguous range of it.
    bins_time_sorted: Vec<bool>,
    /// The back-face normals' neighbour grid of the timed points, built on first use and dropped
    /// once no chunk being coloured needs it ([`BufferedChunk::release_normal_grid`]).
    normal_grid: OnceLock<NormalGrid>,
}

impl BufferedChunk {
    /// Bin `chunk`'s points and keep their times.
    pub fn new(chunk: &PointChunk) -> Self {
        let binned = BinnedPoints::new(&chunk.positions_m);
        let times_s =
            chunk.gps_time_s.as_ref().map(|t| binned.order.par_iter().map(|&i| t[i as usize]).collect::<Vec<f64>>());
        let span_s = times_s.as_deref().and_then(time_span_s);
        let bins_time_sorted = match times_s.as_deref() {
            Some(t) => binned.bins.par_iter().map(|b| t[b.start..b.end].is_sorted()).collect(),
            None => Vec::new(),
        };
        Self { binned, times_s, span_s, bins_time_sorted, normal_grid: OnceLock::new() }
    }

    /// The bins narrowed to the points that may lie within `window_s` of `time_s` (a superset:
    /// callers still test each point): a time-sorted bin to its range within the window widened
    /// by [`NARROWING_MARGIN_S`], any other bin whole. Without times, the bins as they are.
    pub fn bins_within(&self, time_s: f64, window_s: f64) -> Cow<'_, [PointBin]> {
        let Some(times) = self.times_s.as_deref() else { return Cow::Borrowed(&self.binned.bins) };
        if !(time_s.is_finite() && window_s.is_finite()) {
            return Cow::Borrowed(&self.binned.bins);
        }
        let (lo, hi) = (time_s - window_s - NARROWING_MARGIN_S, time_s + window_s + NARROWING_MARGIN_S);
        let bins = self.binned.bins.iter().zip(&self.bins_time_sorted).map(|(b, &sorted)| {
            if !sorted {
                return *b;
            }
            let t = &times[b.start..b.end];
            PointBin {
                start: b.start + t.partition_point(|&x| x < lo),
                end: b.start + t.partition_point(|&x| x <= hi),
                ..*b
            }
        });
        Cow::Owned(bins.collect())
    }

    /// The positions in the read chunk's order (the binned copy scattered back: the same values).
    pub fn positions_in_chunk_order(&self) -> Vec<DVec3> {
        let mut positions_m = vec![DVec3::ZERO; self.binned.positions_m.len()];
        for (&i, p) in self.binned.order.iter().zip(&self.binned.positions_m) {
            positions_m[i as usize] = *p;
        }
        positions_m
    }

    /// The neighbour grid of the points with finite position and time (None: the chunk has no
    /// times).
    pub fn normal_grid(&self) -> Option<&NormalGrid> {
        let times = self.times_s.as_deref()?;
        Some(self.normal_grid.get_or_init(|| NormalGrid::new(&self.binned.positions_m, times)))
    }

    /// Drop the neighbour grid (memory); a later [`BufferedChunk::normal_grid`] rebuilds it.
    pub fn release_normal_grid(&mut self) {
        self.normal_grid.take();
    }
}

/// Earliest and latest finite time of `times_s` (None when there is none).
pub fn time_span_s(times_s: &[f64]) -> Option<(f64, f64)> {
    let (lo, hi) = times_s
        .iter()
        .filter(|t| t.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &t| (a.min(t), b.max(t)));
    (lo <= hi).then_some((lo, hi))
}

/// Whether the buffer `chunks` (read so far) holds every point chunk `at` may need: for a chunk
/// with times, until a read chunk starts after `at`'s end + `ahead_s` (time-ordered input); without
/// times, one chunk after it.
pub fn read_ahead_done(chunks: &VecDeque<BufferedChunk>, at: usize, ahead_s: f64) -> bool {
    match chunks.get(at).and_then(|c| c.span_s) {
        Some((_, hi)) => chunks.back().and_then(|c| c.span_s).is_some_and(|(lo, _)| lo > hi + ahead_s),
        None => chunks.len() > at + 1,
    }
}

/// How many chunks at the front of `chunks` no chunk from `next` on needs (see [`read_ahead_done`]).
pub fn droppable(chunks: &VecDeque<BufferedChunk>, next: usize, ahead_s: f64) -> usize {
    match chunks.get(next).and_then(|c| c.span_s) {
        Some((lo, _)) => {
            chunks.iter().take(next).take_while(|c| c.span_s.is_some_and(|(_, hi)| hi < lo - ahead_s)).count()
        }
        None => next.saturating_sub(1),
    }
}

/// Drop the normal grids of the chunks before `next` that end more than the normal window before
/// chunk `next` starts (no later chunk of time-ordered input reads them; a grid dropped too early
/// is rebuilt, so the answer never depends on this).
pub fn release_normal_grids(chunks: &mut VecDeque<BufferedChunk>, next: usize) {
    let Some((lo, _)) = chunks.get(next).and_then(|c| c.span_s) else { return };
    for c in chunks.iter_mut().take(next) {
        if c.span_s.is_some_and(|(_, hi)| hi < lo - NORMAL_WINDOW_S) {
            c.release_normal_grid();
        }
    }
}

/// Project the points of `chunks` that an image taken at `image_time_s` counts as occluders
/// (those within `window_s` of it; every point where either has no time) into `out`.
pub fn project_occluders<'a>(
    view: &ImageView,
    gpu: Option<(&GpuContext, &ProjectPointsPipeline)>,
    chunks: impl Iterator<Item = &'a BufferedChunk>,
    image_time_s: f64,
    window_s: f64,
    scratch: &mut Vec<f32>,
    out: &mut Vec<ProjectedPoint>,
) -> Result<()> {
    let outside = |t: f64| (t - image_time_s).is_nan() || (t - image_time_s).abs() > window_s;
    for chunk in chunks {
        if chunk.span_s.is_some_and(|(lo, hi)| lo > image_time_s + window_s || hi < image_time_s - window_s) {
            continue;
        }
        let bins = chunk.bins_within(image_time_s, window_s);
        let kept = view.project_bin_list(gpu, &chunk.binned.positions_m, &bins, scratch, out)?;
        let Some(times) = &chunk.times_s else { continue };
        for (bin_index, offset) in kept {
            let Some(bin) = bins.get(bin_index) else { continue };
            let (t, p) = (times.get(bin.start..bin.end).unwrap_or_default(), out.get_mut(offset..).unwrap_or_default());
            for (p, &t) in p.iter_mut().zip(t) {
                if outside(t) {
                    p.code = OUTSIDE_WINDOW_CODE;
                }
            }
        }
    }
    Ok(())
}

/// Depth maps of the images in use, each built once and dropped with its time window.
#[derive(Debug, Default)]
pub struct DepthCache {
    maps: BTreeMap<u32, ViewDepth>,
}

impl DepthCache {
    /// Image `id`'s map, built by `build` on first use.
    pub fn get_or_build(&mut self, id: u32, build: impl FnOnce() -> Result<ViewDepth>) -> Result<&ViewDepth> {
        if let std::collections::btree_map::Entry::Vacant(slot) = self.maps.entry(id) {
            slot.insert(build()?);
        }
        self.maps.get(&id).ok_or_else(|| crate::Error::InvalidInput(format!("depth map {id} lost")))
    }

    /// Drop the maps whose id is not in `keep` (sorted ascending).
    pub fn retain(&mut self, keep: &[u32]) {
        self.maps.retain(|id, _| keep.binary_search(id).is_ok());
    }

    /// Drop every map.
    pub fn clear(&mut self) {
        self.maps.clear();
    }
}
