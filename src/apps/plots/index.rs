//! A uniform grid over plot bounds: the few plots whose box may hold a point, so a point of a
//! 1,000-plot field is tested against one or two polygons, not all.

use std::collections::HashMap;

use glam::DVec2;

use super::plot::Plot;
use super::polygon::bounds;

/// Plots by grid cell.
#[derive(Debug, Clone)]
pub struct PlotIndex {
    cell_m: f64,
    cells: HashMap<(i64, i64), Vec<u32>>,
}

impl PlotIndex {
    /// Grid with cells about the size of the median plot (at least 0.5 m).
    pub fn new(plots: &[Plot]) -> Self {
        let mut sizes: Vec<f64> = plots
            .iter()
            .map(|p| {
                let (lo, hi) = bounds(&p.ring_m);
                (hi - lo).max_element()
            })
            .filter(|s| s.is_finite())
            .collect();
        sizes.sort_by(f64::total_cmp);
        let cell_m = sizes.get(sizes.len() / 2).copied().unwrap_or(1.0).max(0.5);
        let mut cells: HashMap<(i64, i64), Vec<u32>> = HashMap::new();
        for (i, p) in plots.iter().enumerate() {
            let (lo, hi) = bounds(&p.ring_m);
            let (c0, c1) = (cell_of(lo, cell_m), cell_of(hi, cell_m));
            for x in c0.0..=c1.0 {
                for y in c0.1..=c1.1 {
                    cells.entry((x, y)).or_default().push(i as u32);
                }
            }
        }
        Self { cell_m, cells }
    }

    /// Plots (layout order) whose bounds may contain `xy`.
    pub fn candidates(&self, xy: DVec2) -> &[u32] {
        if !xy.is_finite() {
            return &[];
        }
        self.cells.get(&cell_of(xy, self.cell_m)).map_or(&[], Vec::as_slice)
    }
}

fn cell_of(p: DVec2, cell_m: f64) -> (i64, i64) {
    ((p.x / cell_m).floor() as i64, (p.y / cell_m).floor() as i64)
}
