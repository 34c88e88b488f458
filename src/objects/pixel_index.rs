//! The projected points of one image binned by pixel (square cells, counting sort), so that a box
//! visits the cells it overlaps instead of every point: association is O(points + points in boxes).

use crate::kernels::project_points::ProjectedPoint;

/// Cell edge, pixels: a few points per cell for a LiDAR scan, a box spans a handful of cells.
pub const CELL_PX: f64 = 16.0;

/// Indices of the valid (`code == 0`) projected points grouped by cell, row-major.
#[derive(Debug, Clone, Default)]
pub struct PixelIndex {
    /// Left and top edge of cell (0, 0), pixels.
    origin_px: [f64; 2],
    cols: usize,
    rows: usize,
    /// `starts[c]..starts[c + 1]` are cell c's entries in `indices` (len = cells + 1).
    starts: Vec<u32>,
    /// Point indices, ascending within each cell.
    indices: Vec<u32>,
}

impl PixelIndex {
    /// Bin the valid points of `projected` (non-finite pixels are left out: no box holds them).
    pub fn new(projected: &[ProjectedPoint]) -> Self {
        let valid = |p: &ProjectedPoint| p.code == 0 && p.u_px.is_finite() && p.v_px.is_finite();
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in projected.iter().filter(|p| valid(p)) {
            let uv = [f64::from(p.u_px), f64::from(p.v_px)];
            for k in 0..2 {
                lo[k] = lo[k].min(uv[k]);
                hi[k] = hi[k].max(uv[k]);
            }
        }
        if lo[0] > hi[0] {
            return Self::default();
        }
        let span = |k: usize| (((hi[k] - lo[k]) / CELL_PX).floor() as usize).saturating_add(1);
        let mut index = Self { origin_px: lo, cols: span(0), rows: span(1), starts: Vec::new(), indices: Vec::new() };
        let cells: Vec<u32> = projected
            .iter()
            .map(|p| if valid(p) { index.cell_of(f64::from(p.u_px), f64::from(p.v_px)) as u32 } else { u32::MAX })
            .collect();
        let mut counts = vec![0u32; index.cols * index.rows + 1];
        for &c in cells.iter().filter(|&&c| c != u32::MAX) {
            counts[c as usize + 1] += 1;
        }
        for c in 1..counts.len() {
            counts[c] += counts[c - 1];
        }
        index.starts = counts.clone();
        index.indices = vec![0; *counts.last().unwrap_or(&0) as usize];
        // Points in index order, so each cell's list is ascending.
        for (i, &c) in cells.iter().enumerate().filter(|(_, &c)| c != u32::MAX) {
            let slot = &mut counts[c as usize];
            index.indices[*slot as usize] = i as u32;
            *slot += 1;
        }
        index
    }

    fn col_row(&self, u: f64, v: f64) -> (usize, usize) {
        let at = |x: f64, o: f64, n: usize| (((x - o) / CELL_PX).floor().max(0.0) as usize).min(n.saturating_sub(1));
        (at(u, self.origin_px[0], self.cols), at(v, self.origin_px[1], self.rows))
    }

    fn cell_of(&self, u: f64, v: f64) -> usize {
        let (c, r) = self.col_row(u, v);
        r * self.cols + c
    }

    /// Indices (ascending) of the valid points with `u0 <= u < u1` and `v0 <= v < v1`.
    pub fn points_in(&self, projected: &[ProjectedPoint], region_px: [f64; 4]) -> Vec<usize> {
        let [u0, u1, v0, v1] = region_px;
        if self.indices.is_empty() || !(u0 < u1 && v0 < v1) {
            return Vec::new();
        }
        let ((c0, r0), (c1, r1)) = (self.col_row(u0, v0), self.col_row(u1, v1));
        let mut out = Vec::new();
        for r in r0..=r1 {
            let (a, b) = (self.starts[r * self.cols + c0] as usize, self.starts[r * self.cols + c1 + 1] as usize);
            out.extend(self.indices[a..b].iter().map(|&i| i as usize).filter(|&i| {
                let p = &projected[i];
                let (u, v) = (f64::from(p.u_px), f64::from(p.v_px));
                u >= u0 && u < u1 && v >= v0 && v < v1
            }));
        }
        out.sort_unstable();
        out
    }
}
