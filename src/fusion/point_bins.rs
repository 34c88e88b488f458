//! A chunk's points grouped by 2 m cells (cell order, then input order) for per-image culling.

use glam::DVec3;
use rayon::prelude::*;

/// Edge of the cubic cells a chunk's points are binned in for per-image culling, metres.
pub const CULL_CELL_M: f64 = 2.0;

/// One cell of [`BinnedPoints`]: a range of its reordered points and their bounding sphere.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointBin {
    /// First point (index into [`BinnedPoints::positions_m`]).
    pub start: usize,
    /// One past the last point.
    pub end: usize,
    /// Centre of the points' bounding box, mapping frame.
    pub centre_m: DVec3,
    /// Half the box's diagonal (infinite for the bin of non-finite points: never culled).
    pub radius_m: f64,
}

/// A chunk's points grouped by [`CULL_CELL_M`] cells (cell order, then input order), so an image
/// projects only the cells its frustum may contain.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BinnedPoints {
    /// Positions in cell order.
    pub positions_m: Vec<DVec3>,
    /// `order[j]` = index in the chunk of `positions_m[j]` (u32: a chunk holds fewer than 2^32
    /// points; half the memory of usize, and ~10 chunks are buffered).
    pub order: Vec<u32>,
    /// The cells, in order, covering `positions_m` exactly.
    pub bins: Vec<PointBin>,
}

impl BinnedPoints {
    /// Bin `points` (deterministic: a total order on (cell, index)).
    pub fn new(points: &[DVec3]) -> Self {
        let key = |i: usize| {
            let p = points[i];
            if !p.is_finite() {
                return (1u8, 0i64, 0i64, 0i64, i);
            }
            let c = (p / CULL_CELL_M).floor();
            (0u8, c.x as i64, c.y as i64, c.z as i64, i)
        };
        let keys: Vec<_> = (0..points.len()).into_par_iter().map(key).collect();
        // (packed cell, index) when every cell fits 21 bits a coordinate (+-2,097 km): the same
        // order as sorting the wide keys (the packing is monotonic), 16 bytes a key instead of 40.
        let packed: Option<Vec<(u64, u32)>> = keys.par_iter().map(pack_cell_key).collect();
        let (order, cells): (Vec<u32>, Vec<u64>) = match packed {
            Some(mut packed) => {
                packed.par_sort_unstable();
                packed.par_iter().map(|&(c, i)| (i, c)).unzip()
            }
            None => {
                let mut keys = keys;
                keys.par_sort_unstable();
                // Cell ids that differ exactly where the cells differ (consecutive runs).
                let mut id = 0u64;
                let ids = keys.windows(2).map(|w| {
                    id += u64::from((w[0].0, w[0].1, w[0].2, w[0].3) != (w[1].0, w[1].1, w[1].2, w[1].3));
                    id
                });
                let ids: Vec<u64> = keys.first().map(|_| 0).into_iter().chain(ids).collect();
                (keys.iter().map(|k| k.4 as u32).collect(), ids)
            }
        };
        let positions_m: Vec<DVec3> = order.par_iter().map(|&i| points[i as usize]).collect();
        let mut bins = Vec::new();
        let mut start = 0;
        while start < cells.len() {
            let first = cells[start];
            let end = start + cells[start..].iter().take_while(|&&c| c == first).count();
            let (lo, hi) = positions_m[start..end]
                .iter()
                .fold((DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)), |(a, b), p| {
                    (a.min(*p), b.max(*p))
                });
            let finite = positions_m[start].is_finite();
            let (centre_m, radius_m) =
                if finite { ((lo + hi) * 0.5, (hi - lo).length() * 0.5) } else { (DVec3::ZERO, f64::INFINITY) };
            bins.push(PointBin { start, end, centre_m, radius_m });
            start = end;
        }
        Self { positions_m, order, bins }
    }
}

/// Offset of a packed cell coordinate (21 bits each).
const PACK_CELL_OFFSET: i64 = 1 << 20;

/// `(flag, cx, cy, cz, index)` packed into `(u64, u32)` with the same order, None where a cell
/// coordinate or the index does not fit.
fn pack_cell_key(k: &(u8, i64, i64, i64, usize)) -> Option<(u64, u32)> {
    let field = |c: i64| {
        let c = c.checked_add(PACK_CELL_OFFSET)?;
        (0..2 * PACK_CELL_OFFSET).contains(&c).then_some(c as u64)
    };
    let cell = (u64::from(k.0) << 63) | (field(k.1)? << 42) | (field(k.2)? << 21) | field(k.3)?;
    Some((cell, u32::try_from(k.4).ok()?))
}
