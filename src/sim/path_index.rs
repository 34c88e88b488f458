//! A path polyline resampled by arc length with a grid index: nearest station and signed lateral
//! offset of any ground point (road materials, clearance of objects from every pass of a path).

use glam::DVec2;

/// Grid cell of the index, metres (queries look at the 3 x 3 cells around a point, so every path
/// point within `CELL_M` is seen).
const CELL_M: f64 = 8.0;

/// Where a ground point lies relative to the path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathPlace {
    /// Arc length of the nearest path point, metres.
    pub station_m: f64,
    /// Signed distance from the path, metres (positive to the left of travel).
    pub offset_m: f64,
}

/// A polyline with points every `step_m` of arc length, stations and headings.
#[derive(Debug, Clone)]
pub struct PathIndex {
    pub points_m: Vec<DVec2>,
    /// Arc length of each point, metres (first = `first_station_m`).
    pub stations_m: Vec<f64>,
    /// Dense grid over the points' bounds (one cell of margin): point indices per cell.
    grid_min_m: DVec2,
    grid_size: [i64; 2],
    cells: Vec<Vec<u32>>,
}

impl PathIndex {
    /// Resample `dense` (a fine polyline, consecutive points distinct or equal) every `step_m`;
    /// the first point gets station `first_station_m`.
    pub fn new(dense: &[DVec2], step_m: f64, first_station_m: f64) -> Self {
        let mut points_m = vec![dense[0]];
        let mut stations_m = vec![first_station_m];
        let mut carried = 0.0;
        for w in dense.windows(2) {
            let seg = w[1] - w[0];
            let len = seg.length();
            if len <= 0.0 {
                continue;
            }
            let mut along = step_m - carried;
            while along <= len {
                points_m.push(w[0] + seg * (along / len));
                stations_m.push(first_station_m + step_m * (stations_m.len() as f64));
                along += step_m;
            }
            carried = len - (along - step_m);
        }
        let lo = points_m.iter().fold(DVec2::INFINITY, |a, p| a.min(*p)) - DVec2::splat(CELL_M);
        let hi = points_m.iter().fold(DVec2::NEG_INFINITY, |a, p| a.max(*p)) + DVec2::splat(CELL_M);
        let grid_size = [((hi.x - lo.x) / CELL_M) as i64 + 1, ((hi.y - lo.y) / CELL_M) as i64 + 1];
        let mut cells = vec![Vec::new(); (grid_size[0] * grid_size[1]) as usize];
        for (i, p) in points_m.iter().enumerate() {
            let c = ((*p - lo) / CELL_M).floor();
            cells[(c.y as i64 * grid_size[0] + c.x as i64) as usize].push(i as u32);
        }
        Self { points_m, stations_m, grid_min_m: lo, grid_size, cells }
    }

    fn cell(&self, cx: i64, cy: i64) -> &[u32] {
        if (0..self.grid_size[0]).contains(&cx) && (0..self.grid_size[1]).contains(&cy) {
            &self.cells[(cy * self.grid_size[0] + cx) as usize]
        } else {
            &[]
        }
    }

    /// Unit tangent at point `i` (central difference).
    pub fn tangent(&self, i: usize) -> DVec2 {
        let n = self.points_m.len();
        let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
        (self.points_m[b] - self.points_m[a]).normalize_or(DVec2::X)
    }

    /// Point and unit tangent at `station_m` (clamped to the polyline), by linear interpolation.
    pub fn at_station(&self, station_m: f64) -> (DVec2, DVec2) {
        let n = self.points_m.len();
        let step = if n > 1 { self.stations_m[1] - self.stations_m[0] } else { 1.0 };
        let u = ((station_m - self.stations_m[0]) / step).clamp(0.0, (n - 1) as f64);
        let i = (u.floor() as usize).min(n.saturating_sub(2));
        let f = u - i as f64;
        let p = self.points_m[i] * (1.0 - f) + self.points_m[(i + 1).min(n - 1)] * f;
        (p, (self.tangent(i) * (1.0 - f) + self.tangent((i + 1).min(n - 1)) * f).normalize_or(DVec2::X))
    }

    /// Index of the nearest polyline point within about one grid cell of `p`.
    fn nearest_point(&self, p: DVec2) -> Option<usize> {
        let c = ((p - self.grid_min_m) / CELL_M).floor();
        let (cx, cy) = (c.x as i64, c.y as i64);
        let mut best: Option<(f64, usize)> = None;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for &i in self.cell(cx + dx, cy + dy) {
                    let d = (self.points_m[i as usize] - p).length_squared();
                    if best.is_none_or(|(b, _)| d < b) {
                        best = Some((d, i as usize));
                    }
                }
            }
        }
        best.map(|(_, i)| i)
    }

    /// Nearest place on the path (projected on the segment beside the nearest point), or None when
    /// the path is farther than about `CELL_M` from `p`.
    pub fn place(&self, p: DVec2) -> Option<PathPlace> {
        let i = self.nearest_point(p)?;
        let n = self.points_m.len();
        let mut best: Option<(f64, PathPlace)> = None;
        for (a, b) in [(i.saturating_sub(1), i), (i, (i + 1).min(n - 1))] {
            let seg = self.points_m[b] - self.points_m[a];
            let len2 = seg.length_squared();
            let f = if len2 > 0.0 { ((p - self.points_m[a]).dot(seg) / len2).clamp(0.0, 1.0) } else { 0.0 };
            let foot = self.points_m[a] + seg * f;
            let d = (p - foot).length();
            let tangent = if len2 > 0.0 { seg / len2.sqrt() } else { self.tangent(i) };
            let offset_m = tangent.perp_dot(p - foot).signum() * d;
            let station_m = self.stations_m[a] + f * (self.stations_m[b] - self.stations_m[a]);
            if best.is_none_or(|(bd, _)| d < bd) {
                best = Some((d, PathPlace { station_m, offset_m }));
            }
        }
        best.map(|(_, place)| place)
    }

    /// Distance from `p` to the path (infinity beyond the index's reach).
    pub fn distance_m(&self, p: DVec2) -> f64 {
        self.place(p).map_or(f64::INFINITY, |q| q.offset_m.abs())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stations_and_offsets_on_a_circle() {
        let r = 50.0;
        let dense: Vec<DVec2> = (0..=2000)
            .map(|k| {
                let a = k as f64 / 2000.0 * std::f64::consts::PI;
                DVec2::new(r * a.sin(), r - r * a.cos())
            })
            .collect();
        let index = PathIndex::new(&dense, 1.0, -10.0);
        assert!((index.stations_m.len() as f64 - (std::f64::consts::PI * r).floor()).abs() <= 1.0);
        // A point 3 m left of the path (towards the centre) a quarter turn along.
        let p = DVec2::new(r - 3.0, r);
        let place = index.place(p).expect("near the path");
        assert!((place.offset_m - 3.0).abs() < 1e-2, "{place:?}");
        assert!((place.station_m - (-10.0 + 0.5 * std::f64::consts::PI * r)).abs() < 0.05, "{place:?}");
        assert!(index.place(DVec2::new(0.0, 200.0)).is_none());
    }
}
