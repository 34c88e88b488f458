//! Voxel-grid downsampling: one centroid per occupied voxel, in a deterministic (sorted key) order.

use foldhash::fast::FixedState;
use glam::DVec3;
use hashbrown::HashMap;
use rayon::prelude::*;

use crate::geometry::key_packing::{sorted_packed, KeyPacking};
use crate::geometry::voxel_hash_layout::floor_i64;
use crate::{Error, Result};

/// Integer voxel coordinates of a point: `floor(p / voxel_m)` per axis.
#[inline]
pub fn voxel_key(point: DVec3, voxel_m: f64) -> [i64; 3] {
    let c = point / voxel_m;
    [floor_i64(c.x), floor_i64(c.y), floor_i64(c.z)]
}

/// Replace the points of every occupied voxel of edge `voxel_m` by their centroid.
///
/// Output order: voxels sorted by key `(ix, iy, iz)`; within a voxel the sum runs in input order, so
/// the result is bit-identical whatever the thread count. Non-finite points are an error.
pub fn voxel_downsample(points_m: &[DVec3], voxel_m: f64) -> Result<Vec<DVec3>> {
    Ok(voxel_downsample_weighted(points_m, None, voxel_m)?.0)
}

/// [`voxel_downsample`] of points that each stand for `weights[i]` raw points (None = 1 each):
/// weighted centroids and the summed weight per voxel. Downsampling an already downsampled cloud
/// with its counts gives the centroid of the raw points of the fine voxels in each coarse voxel
/// (exactly the raw centroid where the fine voxels nest in the coarse ones).
pub fn voxel_downsample_weighted(
    points_m: &[DVec3],
    weights: Option<&[u32]>,
    voxel_m: f64,
) -> Result<(Vec<DVec3>, Vec<u32>)> {
    let d = downsample(points_m, weights, None, voxel_m)?;
    Ok((d.points_m, d.weights))
}

/// A downsampled cloud carrying normals.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DownsampledWithNormals {
    /// Weighted centroids, in voxel key order.
    pub points_m: Vec<DVec3>,
    /// Summed weight per voxel.
    pub weights: Vec<u32>,
    /// Per voxel the weighted mean of its points' valid normals, normalised (None when none is valid
    /// or they cancel). The normals must share an orientation convention (e.g. facing the sensor).
    pub normals: Vec<Option<DVec3>>,
}

/// [`voxel_downsample_weighted`] that also averages per-point normals: a coarse cloud's normals from
/// a fine one's without a second neighbour search.
pub fn voxel_downsample_with_normals(
    points_m: &[DVec3],
    weights: Option<&[u32]>,
    normals: &[Option<DVec3>],
    voxel_m: f64,
) -> Result<DownsampledWithNormals> {
    if normals.len() != points_m.len() {
        return Err(Error::InvalidInput(format!("{} normals for {} points", normals.len(), points_m.len())));
    }
    downsample(points_m, weights, Some(normals), voxel_m)
}

fn downsample(
    points_m: &[DVec3],
    weights: Option<&[u32]>,
    normals: Option<&[Option<DVec3>]>,
    voxel_m: f64,
) -> Result<DownsampledWithNormals> {
    if weights.is_some_and(|w| w.len() != points_m.len()) {
        return Err(Error::InvalidInput(format!(
            "{} weights for {} points",
            weights.map_or(0, <[u32]>::len),
            points_m.len()
        )));
    }
    if !(voxel_m.is_finite() && voxel_m > 0.0) {
        return Err(Error::InvalidInput(format!("voxel size must be positive and finite, got {voxel_m} m")));
    }
    if let Some(i) = points_m.iter().position(|p| !p.is_finite()) {
        return Err(Error::InvalidInput(format!("point {i} is not finite: {:?}", points_m[i])));
    }
    // Keys relative to the first point's voxel, packed into a u64 (21 bits per axis, biased positive,
    // so the packed order is the (ix, iy, iz) order) when every offset fits: a cheaper hash key.
    let Some(&first) = points_m.first() else { return Ok(DownsampledWithNormals::default()) };
    let origin = voxel_key(first, voxel_m);
    // floor(x / v) is monotonic, so the keys of the bounding box corners bound every key; beyond
    // 2^62 voxels the truncating floor is not exact, so such clouds take the wide keys too.
    let (lo, hi) = points_m.iter().fold((first, first), |(a, b), &p| (a.min(p), b.max(p)));
    let in_range = (lo / voxel_m).abs().max_element().max((hi / voxel_m).abs().max_element()) < 4.0e18;
    let (key_lo, key_hi) = (voxel_key(lo, voxel_m), voxel_key(hi, voxel_m));
    let fits = in_range
        && (0..3).all(|a| {
            let reach = key_lo[a]
                .saturating_sub(origin[a])
                .unsigned_abs()
                .max(key_hi[a].saturating_sub(origin[a]).unsigned_abs());
            reach < PACK_BIAS as u64
        });
    if fits {
        if let Some(d) = sorted_centroids(points_m, weights, normals, voxel_m, key_lo, key_hi) {
            return Ok(d);
        }
        let pack = |p: DVec3| {
            let k = voxel_key(p, voxel_m);
            let o = [0, 1, 2].map(|a| (k[a] - origin[a] + PACK_BIAS) as u64);
            o[0] << (2 * PACK_BITS) | o[1] << PACK_BITS | o[2]
        };
        Ok(centroids_by_key(points_m, weights, normals, pack))
    } else {
        let wide = |p: DVec3| {
            let c = (p / voxel_m).floor();
            [c.x as i64, c.y as i64, c.z as i64]
        };
        Ok(centroids_by_key(points_m, weights, normals, wide))
    }
}

/// Bits per axis of a packed key, and the bias that makes a signed offset non-negative.
const PACK_BITS: u32 = 21;
const PACK_BIAS: i64 = 1 << (PACK_BITS - 1);

/// Points per parallel task of [`sorted_centroids`]' sums (each task ends at a voxel's end).
const SUM_CHUNK_POINTS: usize = 4096;

/// [`centroids_by_key`] by a parallel sort, when every voxel key (within `key_lo..=key_hi`, the
/// cloud's lowest and highest per axis) and point index fit one u64 ([`KeyPacking`]): sorting
/// those orders the points by voxel key `(ix, iy, iz)` and, within a voxel, by index, so each
/// voxel's sums run in input order and are bit-identical to the hash pass's; voxels are summed in
/// parallel (one task per run of whole voxels). None when the bits do not fit.
fn sorted_centroids(
    points_m: &[DVec3],
    weights: Option<&[u32]>,
    normals: Option<&[Option<DVec3>]>,
    voxel_m: f64,
    key_lo: [i64; 3],
    key_hi: [i64; 3],
) -> Option<DownsampledWithNormals> {
    let packing = KeyPacking::new(key_lo, key_hi, points_m.len())?;
    let keyed = sorted_packed(&packing, points_m.par_iter().map(|&p| voxel_key(p, voxel_m)));
    // Task starts: every SUM_CHUNK_POINTS-th sorted point, moved forward to its voxel's start.
    let mut starts = vec![0];
    let mut at = SUM_CHUNK_POINTS;
    while at < keyed.len() {
        while at < keyed.len() && packing.cell(keyed[at]) == packing.cell(keyed[at - 1]) {
            at += 1;
        }
        if at < keyed.len() {
            starts.push(at);
        }
        at += SUM_CHUNK_POINTS;
    }
    starts.push(keyed.len());
    let weight = |i: usize| weights.map_or(1, |w| w[i]);
    let parts: Vec<DownsampledWithNormals> = starts
        .par_windows(2)
        .map(|w| {
            let mut out = DownsampledWithNormals::default();
            for run in keyed[w[0]..w[1]].chunk_by(|a, b| packing.cell(*a) == packing.cell(*b)) {
                // The hash pass's sums, term for term (a weight of 1 adds `p * 1.0 = p`).
                let (mut sum, mut n, mut normal_sum) = (DVec3::ZERO, 0u32, DVec3::ZERO);
                for &v in run {
                    let i = packing.index(v);
                    sum += points_m[i] * f64::from(weight(i));
                    n += weight(i);
                    if let Some(m) = normals.and_then(|m| m[i]) {
                        normal_sum += m * f64::from(weight(i));
                    }
                }
                if n == 0 {
                    continue;
                }
                out.points_m.push(sum / f64::from(n));
                out.weights.push(n);
                if normals.is_some() {
                    let unit = normal_sum.normalize_or_zero();
                    out.normals.push((unit != DVec3::ZERO && unit.is_finite()).then_some(unit));
                }
            }
            out
        })
        .collect();
    let mut out = DownsampledWithNormals::default();
    for part in parts {
        out.points_m.extend(part.points_m);
        out.weights.extend(part.weights);
        out.normals.extend(part.normals);
    }
    Some(out)
}

/// Per-voxel centroids (and mean normals, when given) in key order.
fn centroids_by_key<K: Ord + Copy + Send + std::hash::Hash>(
    points_m: &[DVec3],
    weights: Option<&[u32]>,
    normals: Option<&[Option<DVec3>]>,
    key: impl Fn(DVec3) -> K,
) -> DownsampledWithNormals {
    let weight = |i: usize| weights.map_or(1, |w| w[i]);
    // Raw scans hold several points per voxel; weighted input is an already downsampled cloud, whose
    // coarser voxels hold only a few (a table grown while filling is rebuilt each time).
    let expected_voxels = if weights.is_some() { points_m.len() * 3 / 4 } else { points_m.len() / 4 };
    // A weight of 1 adds `p * 1.0 = p`: the unweighted sums are bit-identical to plain sums.
    let Some(normals) = normals else {
        let voxels = sums_by_key(points_m, expected_voxels, &key, |v: &mut (DVec3, u32), i| {
            v.0 += points_m[i] * f64::from(weight(i));
            v.1 += weight(i);
        });
        let (points_m, weights) = voxels.into_iter().map(|(_, (sum, n))| (sum / f64::from(n), n)).unzip();
        return DownsampledWithNormals { points_m, weights, normals: Vec::new() };
    };
    let voxels = sums_by_key(points_m, expected_voxels, &key, |v: &mut (DVec3, u32, DVec3), i| {
        let w = f64::from(weight(i));
        v.0 += points_m[i] * w;
        v.1 += weight(i);
        if let Some(n) = normals[i] {
            v.2 += n * w;
        }
    });
    let mut out = DownsampledWithNormals::default();
    for (_, (sum, n, normal_sum)) in voxels {
        out.points_m.push(sum / f64::from(n));
        out.weights.push(n);
        let unit = normal_sum.normalize_or_zero();
        out.normals.push((unit != DVec3::ZERO && unit.is_finite()).then_some(unit));
    }
    out
}

/// One pass adding every point `i` into its voxel's sums `V` in input order, then the voxels of
/// non-zero weight in key order: the same sums as a sort by (key, index), in O(n + m log m) for m
/// voxels. The value type is as small as the caller needs (the table is the pass's memory traffic).
fn sums_by_key<K: Ord + Copy + Send + std::hash::Hash, V: Default + Copy + Send + HasWeight>(
    points_m: &[DVec3],
    expected_voxels: usize,
    key: &impl Fn(DVec3) -> K,
    add: impl Fn(&mut V, usize),
) -> Vec<(K, V)> {
    let mut sums: HashMap<K, V, FixedState> =
        HashMap::with_capacity_and_hasher(expected_voxels + 16, FixedState::default());
    for (i, &p) in points_m.iter().enumerate() {
        add(sums.entry(key(p)).or_default(), i);
    }
    let mut voxels: Vec<(K, V)> = sums.into_iter().filter(|v| v.1.weight() > 0).collect();
    voxels.par_sort_unstable_by_key(|v| v.0);
    voxels
}

/// The summed weight of a voxel's sums (0 = a voxel of zero-weight points only, dropped).
trait HasWeight {
    fn weight(&self) -> u32;
}

impl HasWeight for (DVec3, u32) {
    fn weight(&self) -> u32 {
        self.1
    }
}

impl HasWeight for (DVec3, u32, DVec3) {
    fn weight(&self) -> u32 {
        self.1
    }
}
