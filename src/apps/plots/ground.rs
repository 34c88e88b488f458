//! The ground model of a field: the lowest LiDAR point per grid cell, read as the lower quartile
//! of the non-empty cells of the 5 x 5 neighbourhood. Robust to cells whose lowest point is canopy
//! (dense crops seen at a grazing angle from a tractor hide the soil of whole cells) as long as a
//! quarter of the neighbourhood shows soil; on a slope it reads about one cell low.

use glam::{DVec2, DVec3};

/// Cells on each side of a point's cell that its ground height looks at.
pub const WINDOW_CELLS: usize = 2;

/// Lowest z per cell over a rectangle.
#[derive(Debug, Clone)]
pub struct GroundGrid {
    pub cell_m: f64,
    pub origin_m: DVec2,
    pub size: [usize; 2],
    /// Lowest z per cell, row-major; +inf where no point fell.
    lowest_z_m: Vec<f64>,
    /// The ground height of each cell once [`Self::finish`] ran (NaN: none), row-major.
    ground_z_m: Vec<f64>,
}

impl GroundGrid {
    /// A grid over `[lo, hi]` with `cell_m` cells (memory: one f64 per cell).
    pub fn new(lo: DVec2, hi: DVec2, cell_m: f64) -> Self {
        let size =
            [((hi.x - lo.x) / cell_m).ceil().max(1.0) as usize, ((hi.y - lo.y) / cell_m).ceil().max(1.0) as usize];
        Self { cell_m, origin_m: lo, size, lowest_z_m: vec![f64::INFINITY; size[0] * size[1]], ground_z_m: Vec::new() }
    }

    fn cell(&self, xy: DVec2) -> Option<(usize, usize)> {
        let c = ((xy - self.origin_m) / self.cell_m).floor();
        (c.x >= 0.0 && c.y >= 0.0 && (c.x as usize) < self.size[0] && (c.y as usize) < self.size[1])
            .then_some((c.x as usize, c.y as usize))
    }

    /// Takes a point into the model (points outside the grid are ignored).
    pub fn add(&mut self, p: DVec3) {
        if !self.ground_z_m.is_empty() {
            return;
        }
        if let Some((x, y)) = self.cell(p.truncate()) {
            let z = &mut self.lowest_z_m[y * self.size[0] + x];
            *z = z.min(p.z);
        }
    }

    /// Freezes the model: every cell's ground height computed once ([`Self::ground_z_m`] is then
    /// a lookup). Points added later are ignored.
    pub fn finish(&mut self) {
        let mut ground = vec![f64::NAN; self.lowest_z_m.len()];
        for y in 0..self.size[1] {
            for x in 0..self.size[0] {
                ground[y * self.size[0] + x] = self.window_quartile(x, y).unwrap_or(f64::NAN);
            }
        }
        self.ground_z_m = ground;
    }

    /// Ground height under `xy` (see [`Self::window_quartile`]); None where there is none.
    pub fn ground_z_m(&self, xy: DVec2) -> Option<f64> {
        let (cx, cy) = self.cell(xy)?;
        match self.ground_z_m.get(cy * self.size[0] + cx) {
            Some(z) => Some(*z).filter(|z| !z.is_nan()),
            None => self.window_quartile(cx, cy),
        }
    }

    /// The ground height of cell (cx, cy): the lower quartile (nearest rank below) of the lowest points of
    /// the non-empty cells within [`WINDOW_CELLS`] cells; None where all are empty or outside.
    fn window_quartile(&self, cx: usize, cy: usize) -> Option<f64> {
        let mut near = [0.0f64; (2 * WINDOW_CELLS + 1) * (2 * WINDOW_CELLS + 1)];
        let mut n = 0;
        let r = WINDOW_CELLS;
        for y in cy.saturating_sub(r)..=(cy + r).min(self.size[1] - 1) {
            for x in cx.saturating_sub(r)..=(cx + r).min(self.size[0] - 1) {
                let z = self.lowest_z_m[y * self.size[0] + x];
                if z.is_finite() {
                    near[n] = z;
                    n += 1;
                }
            }
        }
        if n == 0 {
            return None;
        }
        let near = &mut near[..n];
        near.sort_by(f64::total_cmp);
        Some(near[(n - 1) / 4])
    }
}
