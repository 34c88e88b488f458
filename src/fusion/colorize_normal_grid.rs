//! The back-face normals' neighbour search: each buffered chunk's timed points sorted once by
//! cell (edge [`NORMAL_RADIUS_M`]), as columns of coordinates, so a query cell's 27 neighbouring
//! cells are 9 contiguous runs (one per (x, y) column, three cells along z) in every chunk's array,
//! found by cursors that only move forward while the queries walk the same cell order.
//!
//! The candidate set of a query is every buffered point within the radius and window, whatever
//! the array layout, so the moments (integer sums) are the same bits as a brute-force search.

use glam::DVec3;
use rayon::prelude::*;

/// Neighbourhood radius, metres (below a pole's diameter, so one side's points decide; 0.25 m
/// mixed both sides of thin poles: numpy replica on the 200 m corridor).
pub const NORMAL_RADIUS_M: f64 = 0.15;
/// Neighbours are scanned within this many seconds of the point: several rotations, so a thin
/// pole's points span several heights (one rotation's single ring made its PCA normal vertical;
/// replica on the corridor: 0.1 s caught 40 % of the back-facing painted points, 1.0 s 76 %, with
/// no truly visible pair of 1,500 sampled rejected).
pub const NORMAL_WINDOW_S: f64 = 1.0;

/// A cell index of the normal search (`floor(p / NORMAL_RADIUS_M)`). i32: the cell of a point up
/// to 3.2e8 m from the origin, beyond any Earth-fixed frame.
pub type Cell = [i32; 3];

fn cell_of(p: DVec3) -> Cell {
    let c = (p / NORMAL_RADIUS_M).floor();
    [c.x as i32, c.y as i32, c.z as i32]
}

/// One chunk's points with finite position and time, sorted by (cell, binned index); columns.
#[derive(Debug, Default)]
pub struct NormalGrid {
    pub cells: Vec<Cell>,
    pub x_m: Vec<f64>,
    pub y_m: Vec<f64>,
    pub z_m: Vec<f64>,
    pub t_s: Vec<f64>,
    /// Index of each entry in the chunk's binned order.
    pub binned: Vec<u32>,
}

impl NormalGrid {
    /// The grid of `positions_m` with `times_s` (same order; non-finite entries left out).
    pub fn new(positions_m: &[DVec3], times_s: &[f64]) -> Self {
        let mut keyed: Vec<(Cell, u32)> = positions_m
            .par_iter()
            .zip(times_s)
            .enumerate()
            .filter(|(_, (p, t))| p.is_finite() && t.is_finite())
            .map(|(j, (p, _))| (cell_of(*p), j as u32))
            .collect();
        keyed.par_sort_unstable();
        let column =
            |f: &(dyn Fn(usize) -> f64 + Sync)| -> Vec<f64> { keyed.par_iter().map(|&(_, j)| f(j as usize)).collect() };
        let x_m = column(&|j| positions_m[j].x);
        let y_m = column(&|j| positions_m[j].y);
        let z_m = column(&|j| positions_m[j].z);
        let t_s = column(&|j| times_s[j]);
        let (cells, binned) = keyed.into_iter().unzip();
        Self { cells, x_m, y_m, z_m, t_s, binned }
    }

    pub fn len(&self) -> usize {
        self.cells.len()
    }

    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }
}

/// Integer moments of a neighbourhood: count, offset sums and the six product sums (xx, xy, xz,
/// yy, yz, zz), offsets in quanta from the query point.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Moments {
    pub count: i64,
    pub sum: [i64; 3],
    pub products: [i64; 6],
}

/// Offsets are summed in units of 2^-16 m.
const QUANTUM_PER_M: f64 = 65_536.0;

/// `x_m` in quanta, rounded half away from zero: `round()` without its libm call (x86-64's baseline
/// has no rounding instruction). |x| < 2^13 quanta here, so the sum `x + 0.5` is within 2^-39 of
/// exact and can only round across an integer when x's fraction is that close to one half;
/// elsewhere this equals `(x * QUANTUM_PER_M).round()` (same bytes on the 200 m corridor).
#[inline]
fn quantum(x_m: f64) -> i64 {
    let x = x_m * QUANTUM_PER_M;
    (x + 0.5f64.copysign(x)) as i64
}

/// Lexicographic `a < b` with `b` widened (keys of neighbouring cells may leave i32's range).
#[inline]
fn cell_less(a: &Cell, b: [i64; 3]) -> bool {
    [i64::from(a[0]), i64::from(a[1]), i64::from(a[2])] < b
}

/// First index at or after `from` whose cell is not below `key`, given every cell before `from`
/// is below it (exponential then binary search: cheap when the answer is near `from`).
fn advance(cells: &[Cell], from: usize, key: [i64; 3]) -> usize {
    let (mut lo, mut hi, mut step) = (from, from, 1);
    while hi < cells.len() && cell_less(&cells[hi], key) {
        lo = hi + 1;
        hi = from + step;
        step *= 2;
    }
    let hi = hi.min(cells.len());
    lo + cells[lo..hi].partition_point(|c| cell_less(c, key))
}

/// The 9 (x, y) columns around a cell, each three cells along z: [first, end) per column.
#[derive(Clone, Copy)]
struct Columns([(usize, usize); 9]);

impl Columns {
    /// Move every column's range forward to the cell `c` (cells visited in increasing order).
    fn advance_to(&mut self, cells: &[Cell], c: Cell) {
        let (x, y, z) = (i64::from(c[0]), i64::from(c[1]), i64::from(c[2]));
        for (k, range) in self.0.iter_mut().enumerate() {
            let (dx, dy) = (k as i64 / 3 - 1, k as i64 % 3 - 1);
            range.0 = advance(cells, range.0, [x + dx, y + dy, z - 1]);
            range.1 = advance(cells, range.0.max(range.1), [x + dx, y + dy, z + 2]);
        }
    }
}

/// Queries per parallel task (rounded up to the end of a cell).
const BLOCK_QUERIES: usize = 2048;

/// `finish(binned index, moments)` of every entry of `queries` (each point counts itself), the
/// moments taken over the neighbours within [`NORMAL_RADIUS_M`] and [`NORMAL_WINDOW_S`] among
/// `grids` (which must include `queries`' own points); in `queries`' order.
pub fn map_neighbour_moments<T: Send>(
    queries: &NormalGrid,
    grids: &[&NormalGrid],
    finish: &(dyn Fn(u32, &Moments) -> T + Sync),
) -> Vec<T> {
    let n = queries.len();
    let mut starts = vec![0];
    let mut at = BLOCK_QUERIES;
    while at < n {
        let c = queries.cells[at - 1];
        at += queries.cells[at..].iter().take_while(|&&q| q == c).count();
        if at < n {
            starts.push(at);
        }
        at += BLOCK_QUERIES;
    }
    starts.push(n);
    let blocks: Vec<(usize, usize)> = starts.windows(2).map(|w| (w[0], w[1])).collect();
    blocks.into_par_iter().flat_map_iter(|(first, end)| block_moments(queries, grids, first, end, finish)).collect()
}

fn block_moments<T>(
    queries: &NormalGrid,
    grids: &[&NormalGrid],
    first: usize,
    end: usize,
    finish: &(dyn Fn(u32, &Moments) -> T + Sync),
) -> Vec<T> {
    let mut columns = vec![Columns([(0, 0); 9]); grids.len()];
    let mut out = Vec::with_capacity(end - first);
    let mut inside = Vec::new();
    let mut i = first;
    while i < end {
        let c = queries.cells[i];
        let group_end = i + queries.cells[i..end].iter().take_while(|&&q| q == c).count();
        let mut candidates = 0;
        for (cols, g) in columns.iter_mut().zip(grids) {
            cols.advance_to(&g.cells, c);
            candidates += cols.0.iter().map(|&(a, b)| b - a).sum::<usize>();
        }
        // One slot past the last candidate: the branch-free gather always writes one.
        inside.resize(candidates + 1, [0.0; 3]);
        for q in i..group_end {
            let p = [queries.x_m[q], queries.y_m[q], queries.z_m[q]];
            let mut found = 0;
            for (cols, g) in columns.iter().zip(grids) {
                for &(a, b) in &cols.0 {
                    found = gather_inside(g, a, b, p, queries.t_s[q], &mut inside, found);
                }
            }
            out.push(finish(queries.binned[q], &moments_of(&inside[..found])));
        }
        i = group_end;
    }
    out
}

/// Append to `inside` (from `found` on) the offsets from `p_m` of `g`'s entries `a..b` within
/// [`NORMAL_RADIUS_M`] and [`NORMAL_WINDOW_S`] of (`p_m`, `t_s`); returns the new count. Branch
/// free: every entry is written, and the count moves on only for one inside.
#[inline]
fn gather_inside(
    g: &NormalGrid,
    a: usize,
    b: usize,
    p_m: [f64; 3],
    t_s: f64,
    inside: &mut [[f64; 3]],
    found: usize,
) -> usize {
    let r2 = NORMAL_RADIUS_M * NORMAL_RADIUS_M;
    let (xs, ys, zs, ts) = (&g.x_m[a..b], &g.y_m[a..b], &g.z_m[a..b], &g.t_s[a..b]);
    let slots = &mut inside[found..found + (b - a) + 1];
    let mut n = 0;
    for (((x, y), z), t) in xs.iter().zip(ys).zip(zs).zip(ts) {
        let (dx, dy, dz) = (x - p_m[0], y - p_m[1], z - p_m[2]);
        // Same expression as DVec3::length_squared (x*x + y*y + z*z, left to right); every
        // value is finite, so this is the negation of `d2 > r2 || |dt| > window`.
        let keep = (dx * dx + dy * dy + dz * dz <= r2) & ((t - t_s).abs() <= NORMAL_WINDOW_S);
        slots[n] = [dx, dy, dz];
        n += usize::from(keep);
    }
    found + n
}

/// Integer moments of the offsets `d_m` (quantised).
fn moments_of(d_m: &[[f64; 3]]) -> Moments {
    let (mut s0, mut s1, mut s2) = (0i64, 0i64, 0i64);
    let (mut p0, mut p1, mut p2, mut p3, mut p4, mut p5) = (0i64, 0i64, 0i64, 0i64, 0i64, 0i64);
    for d in d_m {
        let (x, y, z) = (quantum(d[0]), quantum(d[1]), quantum(d[2]));
        s0 += x;
        s1 += y;
        s2 += z;
        p0 += x * x;
        p1 += x * y;
        p2 += x * z;
        p3 += y * y;
        p4 += y * z;
        p5 += z * z;
    }
    Moments { count: d_m.len() as i64, sum: [s0, s1, s2], products: [p0, p1, p2, p3, p4, p5] }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute force over every pair: the moments are the same integers, whatever the grids' split.
    #[test]
    fn moments_match_brute_force_across_split_grids() {
        let mut state = 12_345u64;
        let mut next = || {
            state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut positions, mut times) = (Vec::new(), Vec::new());
        for _ in 0..3000 {
            positions.push(DVec3::new(next() * 1.2 - 0.6, next() * 0.9, next() * 0.5 - 3.0));
            times.push(next() * 3.0);
        }
        positions[7] = DVec3::new(f64::NAN, 0.0, 0.0);
        times[9] = f64::NAN;
        let whole = NormalGrid::new(&positions, &times);
        let (a, b) =
            (NormalGrid::new(&positions[..1000], &times[..1000]), NormalGrid::new(&positions[1000..], &times[1000..]));
        let got = map_neighbour_moments(&whole, &[&a, &b], &|j, m| (j, *m));
        assert_eq!(got.len(), 2998);
        for (j, m) in got {
            let (p, t) = (positions[j as usize], times[j as usize]);
            let mut want = Moments::default();
            for (q, tq) in positions.iter().zip(&times) {
                let d = *q - p;
                if !q.is_finite()
                    || !tq.is_finite()
                    || d.length_squared() > NORMAL_RADIUS_M * NORMAL_RADIUS_M
                    || (tq - t).abs() > NORMAL_WINDOW_S
                {
                    continue;
                }
                let v = [quantum(d.x), quantum(d.y), quantum(d.z)];
                want.count += 1;
                for (sum, x) in want.sum.iter_mut().zip(v) {
                    *sum += x;
                }
                want.products = [
                    want.products[0] + v[0] * v[0],
                    want.products[1] + v[0] * v[1],
                    want.products[2] + v[0] * v[2],
                    want.products[3] + v[1] * v[1],
                    want.products[4] + v[1] * v[2],
                    want.products[5] + v[2] * v[2],
                ];
            }
            assert_eq!(m, want, "point {j}");
        }
    }
}
