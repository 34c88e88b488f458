//! A uniform grid over the horizontal plane for "which items lie within R of this point" queries:
//! the simulator's per-image and per-corner stages look only at nearby items, so a long corridor
//! costs linear, not quadratic, time.

use std::collections::HashMap;

use glam::DVec2;

/// Items (by index) bucketed into square cells of `cell_m`.
#[derive(Debug, Clone)]
pub struct PlaneGrid {
    cell_m: f64,
    cells: HashMap<(i64, i64), Vec<usize>>,
}

impl PlaneGrid {
    /// Bucket `positions[i]` (horizontal coordinates, metres) as item `i`; `cell_m` > 0.
    pub fn new(cell_m: f64, positions: impl IntoIterator<Item = DVec2>) -> Self {
        let mut cells: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
        for (i, p) in positions.into_iter().enumerate() {
            cells.entry(Self::key(cell_m, p)).or_default().push(i);
        }
        Self { cell_m, cells }
    }

    fn key(cell_m: f64, p: DVec2) -> (i64, i64) {
        ((p.x / cell_m).floor() as i64, (p.y / cell_m).floor() as i64)
    }

    /// Every item whose position is within `radius_m` of `center` on each axis (a superset of
    /// those within `radius_m` in the plane, hence in space), ascending by index. Conservative by
    /// construction: `floor(x / cell)` is monotonic in x, so an item with
    /// `|x - cx| <= r` has its cell between the cells of `cx - r` and `cx + r`.
    pub fn near(&self, center: DVec2, radius_m: f64) -> Vec<usize> {
        let (lo, hi) = (Self::key(self.cell_m, center - radius_m), Self::key(self.cell_m, center + radius_m));
        let mut out = Vec::new();
        for cx in lo.0..=hi.0 {
            for cy in lo.1..=hi.1 {
                if let Some(items) = self.cells.get(&(cx, cy)) {
                    out.extend_from_slice(items);
                }
            }
        }
        out.sort_unstable();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn near_is_a_superset_of_the_items_in_range_in_index_order() {
        // A pseudo-random cloud (a fixed LCG) checked against brute force.
        let mut s = 12345u64;
        let mut next = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 * 400.0 - 200.0
        };
        let points: Vec<DVec2> = (0..2000).map(|_| DVec2::new(next(), next())).collect();
        let grid = PlaneGrid::new(25.0, points.iter().copied());
        for q in [DVec2::ZERO, DVec2::new(-199.0, 37.5), DVec2::new(50.0, 50.0), DVec2::new(400.0, 0.0)] {
            let near = grid.near(q, 25.0);
            assert!(near.windows(2).all(|w| w[0] < w[1]), "ascending, no repeats");
            let truth: Vec<usize> = (0..points.len()).filter(|&i| points[i].distance(q) <= 25.0).collect();
            assert!(truth.iter().all(|i| near.binary_search(i).is_ok()), "query {q}: missed an item in range");
            // And it prunes: at most the 3x3 cells around the query (9 x 625 m^2 of 160,000 m^2).
            assert!(near.len() * 10 < points.len(), "query {q}: {} candidates", near.len());
        }
    }
}
