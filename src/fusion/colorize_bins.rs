//! Per-bin slices of a colorize chunk's points: the bins an image's frustum keeps, as disjoint
//! mutable slices (parallel per-point work) and as point ranges.

use super::point_bins::PointBin;

/// Split `items` (in binned order, or empty) into the kept `bins`' slices (empty ones for empty
/// `items`), in `kept` order.
pub(super) fn bin_slices<'c, T>(items: &'c mut [T], bins: &[PointBin], kept: &[(usize, usize)]) -> Vec<&'c mut [T]> {
    if items.is_empty() {
        return kept.iter().filter(|&&(b, _)| b < bins.len()).map(|_| &mut [][..]).collect();
    }
    let mut slices = Vec::with_capacity(kept.len());
    let (mut rest, mut consumed) = (items, 0);
    for &(bin_index, _) in kept {
        let Some(bin) = bins.get(bin_index) else { continue };
        let (_, tail) = std::mem::take(&mut rest).split_at_mut(bin.start - consumed);
        let (mine, tail) = tail.split_at_mut(bin.end - bin.start);
        slices.push(mine);
        (rest, consumed) = (tail, bin.end);
    }
    slices
}

/// The kept bins as (first point, offset of its projections, point count).
pub(super) fn bin_ranges(bins: &[PointBin], kept: &[(usize, usize)]) -> Vec<(usize, usize, usize)> {
    kept.iter().filter_map(|&(b, offset)| bins.get(b).map(|bin| (bin.start, offset, bin.end - bin.start))).collect()
}
