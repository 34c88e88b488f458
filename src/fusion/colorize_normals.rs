//! Back-face test for colorization: each point's surface normal by PCA of its neighbours scanned
//! within [`NORMAL_WINDOW_S`] of it, oriented towards the scanner at its time; a point whose normal faces away
//! from a camera is not visible to it (a pole's or trunk's far side, a box's side face behind its
//! front), whatever the depth map's tolerance.
//!
//! Chunk-independent: the neighbours are every buffered point within [`NORMAL_RADIUS_M`] and
//! [`NORMAL_WINDOW_S`] of the point (the colorize buffer holds more than that on either side), and
//! their moments are summed as integers (offsets quantised to 2^-16 m), so the sums, hence the
//! normals, are the same bits whatever the chunking or thread count.

use std::collections::HashMap;

use foldhash::fast::FixedState;

use glam::DVec3;
use rayon::prelude::*;

use super::colorize_occluders::BufferedChunk;
use crate::geometry::linalg::symmetric_eigen;
use crate::geometry::Pose;
use crate::trajectory::Trajectory;

/// Neighbourhood radius, metres (below a pole's diameter, so one side's points decide; 0.25 m
/// mixed both sides of thin poles: numpy replica on the 200 m corridor).
pub const NORMAL_RADIUS_M: f64 = 0.15;
/// Neighbours are scanned within this many seconds of the point: several rotations, so a thin
/// pole's points span several heights (one rotation's single ring made its PCA normal vertical;
/// replica on the corridor: 0.1 s caught 40 % of the back-facing painted points, 1.0 s 76 %, with
/// no truly visible pair of 1,500 sampled rejected).
pub const NORMAL_WINDOW_S: f64 = 1.0;
/// Fewer neighbours (the point included) give no normal.
const MIN_NEIGHBOURS: i64 = 6;
/// The plane must be clear: middle eigenvalue at least this many times the smallest.
const MIN_EIGEN_RATIO: f64 = 4.0;
/// Offsets are summed in units of 2^-16 m.
const QUANTUM_PER_M: f64 = 65_536.0;

/// Scanner positions along the trajectory: the body pose at a time times the LiDAR's lever arm.
pub struct ScannerPath<'a> {
    pub trajectory: &'a Trajectory,
    pub lever_arm_m: DVec3,
}

impl ScannerPath<'_> {
    fn at(&self, time_s: f64) -> Option<DVec3> {
        let pose: Pose = self.trajectory.world_from_body_at(time_s).ok()?;
        Some(pose.transform_point(self.lever_arm_m))
    }
}

type Cell = (i64, i64, i64);

fn cell_of(p: DVec3) -> Cell {
    let c = (p / NORMAL_RADIUS_M).floor();
    (c.x as i64, c.y as i64, c.z as i64)
}

/// Unit normals (oriented towards the scanner at the point's time) of `context[at]`'s points in
/// its `binned` order; zero where there is none (no time, too few neighbours, not planar, no
/// scanner position). `context` must hold every point within [`NORMAL_WINDOW_S`] of the chunk.
pub fn chunk_normals(context: &[&BufferedChunk], at: usize, scanner: &ScannerPath<'_>) -> Vec<DVec3> {
    let Some(cur) = context.get(at) else { return Vec::new() };
    let n = cur.binned.positions_m.len();
    let (Some(times), Some((lo, hi))) = (cur.times_s.as_deref(), cur.span_s) else { return vec![DVec3::ZERO; n] };
    // Every buffered point within the window of the chunk's span, hashed by cell.
    let mut points: Vec<(DVec3, f64)> = Vec::new();
    for c in context {
        let (Some(t), Some((clo, chi))) = (c.times_s.as_deref(), c.span_s) else { continue };
        if clo > hi + NORMAL_WINDOW_S || chi < lo - NORMAL_WINDOW_S {
            continue;
        }
        for (p, &t) in c.binned.positions_m.iter().zip(t) {
            if p.is_finite() && t >= lo - NORMAL_WINDOW_S && t <= hi + NORMAL_WINDOW_S {
                points.push((*p, t));
            }
        }
    }
    // The points sorted by cell (in parallel; ties by index, so a cell's members keep their order),
    // and each cell's range in that order.
    let mut keyed: Vec<(Cell, u32)> =
        points.par_iter().enumerate().map(|(k, (p, _))| (cell_of(*p), k as u32)).collect();
    keyed.par_sort_unstable();
    let mut grid: HashMap<Cell, (usize, usize), FixedState> = HashMap::with_hasher(FixedState::default());
    let mut first = 0;
    while first < keyed.len() {
        let end = first + keyed[first..].iter().take_while(|q| q.0 == keyed[first].0).count();
        grid.insert(keyed[first].0, (first, end));
        first = end;
    }
    // Queries grouped by cell: one gather of the 27 neighbouring cells serves the whole group.
    let mut queries: Vec<(Cell, u32)> = (0..n)
        .filter(|&j| cur.binned.positions_m[j].is_finite() && times[j].is_finite())
        .map(|j| (cell_of(cur.binned.positions_m[j]), j as u32))
        .collect();
    queries.par_sort_unstable();
    let mut groups = Vec::new();
    let mut start = 0;
    while start < queries.len() {
        let end = start + queries[start..].iter().take_while(|q| q.0 == queries[start].0).count();
        groups.push(&queries[start..end]);
        start = end;
    }
    let found: Vec<Vec<(u32, DVec3)>> = groups
        .into_par_iter()
        .map(|group| {
            let (cx, cy, cz) = group[0].0;
            let mut candidates: Vec<(DVec3, f64)> = Vec::new();
            for dx in -1..=1 {
                for dy in -1..=1 {
                    for dz in -1..=1 {
                        if let Some(&(a, b)) = grid.get(&(cx + dx, cy + dy, cz + dz)) {
                            candidates.extend(keyed[a..b].iter().map(|&(_, k)| points[k as usize]));
                        }
                    }
                }
            }
            group
                .iter()
                .map(|&(_, j)| {
                    let (p, t) = (cur.binned.positions_m[j as usize], times[j as usize]);
                    (j, normal_at(p, t, &candidates, scanner))
                })
                .collect()
        })
        .collect();
    let mut normals = vec![DVec3::ZERO; n];
    for (j, normal) in found.into_iter().flatten() {
        normals[j as usize] = normal;
    }
    normals
}

/// The oriented PCA normal at `p` (time `t`) from the `candidates` within reach (zero: none).
/// Integer moments (count, offset sums, product sums): exact, so the order of `candidates` does
/// not matter.
fn normal_at(p: DVec3, t: f64, candidates: &[(DVec3, f64)], scanner: &ScannerPath<'_>) -> DVec3 {
    let r2 = NORMAL_RADIUS_M * NORMAL_RADIUS_M;
    let (mut count, mut s, mut ss) = (0i64, [0i64; 3], [0i64; 6]);
    for &(q, tq) in candidates {
        let d = q - p;
        if d.length_squared() > r2 || (tq - t).abs() > NORMAL_WINDOW_S {
            continue;
        }
        let v = [quantum(d.x), quantum(d.y), quantum(d.z)];
        count += 1;
        for a in 0..3 {
            s[a] += v[a];
        }
        ss[0] += v[0] * v[0];
        ss[1] += v[0] * v[1];
        ss[2] += v[0] * v[2];
        ss[3] += v[1] * v[1];
        ss[4] += v[1] * v[2];
        ss[5] += v[2] * v[2];
    }
    if count < MIN_NEIGHBOURS {
        return DVec3::ZERO;
    }
    let m = |k: usize, a: usize, b: usize| ss[k] as f64 - s[a] as f64 * s[b] as f64 / count as f64;
    let cov = [
        [m(0, 0, 0), m(1, 0, 1), m(2, 0, 2)],
        [m(1, 0, 1), m(3, 1, 1), m(4, 1, 2)],
        [m(2, 0, 2), m(4, 1, 2), m(5, 2, 2)],
    ];
    let (values, vectors) = symmetric_eigen(&cov);
    // NaN eigenvalues fail too.
    let planar = values[1] > MIN_EIGEN_RATIO * values[0].max(0.0);
    if !planar {
        return DVec3::ZERO;
    }
    let normal = DVec3::from_array(vectors[0]).normalize_or_zero();
    match scanner.at(t) {
        Some(s) if normal.dot(s - p) < 0.0 => -normal,
        Some(_) => normal,
        None => DVec3::ZERO,
    }
}

/// `x_m` in quanta, rounded half away from zero: `round()` without its libm call (x86-64's baseline
/// has no rounding instruction). |x| < 2^13 quanta here, so the sum `x + 0.5` is within 2^-39 of
/// exact and can only round across an integer when x's fraction is that close to one half;
/// elsewhere this equals `(x * QUANTUM_PER_M).round()` (same bytes on the 200 m corridor).
#[inline]
fn quantum(x_m: f64) -> i64 {
    let x = x_m * QUANTUM_PER_M;
    (x + 0.5f64.copysign(x)) as i64
}

/// Whether a point at `p_m` with unit `normal` (zero: unknown) faces away from a camera at
/// `camera_m`: `n . (c - p) < -min_cos |c - p|`.
pub fn faces_away(normal: DVec3, p_m: DVec3, camera_m: DVec3, min_cos: f64) -> bool {
    let v = camera_m - p_m;
    normal != DVec3::ZERO && normal.dot(v) < -min_cos * v.length()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::PointChunk;

    /// A vertical cylinder (radius 0.3 m, axis at x = 4) and a facade plane (y = 3), scanned from
    /// the origin: every normal found is the analytic one (radial / -y) within 20 deg (patches at the
    /// scanned half's edge lean towards their centroid), oriented
    /// towards the scanner; a camera behind the cylinder sees its scanned side as facing away.
    #[test]
    fn normals_match_the_analytic_surfaces_and_face_the_scanner() {
        let (mut positions_m, mut times) = (Vec::new(), Vec::new());
        let mut truth = Vec::new();
        for k in 0..40 {
            let z = 0.05 * f64::from(k);
            for a in -20..=20 {
                // The scanner-facing half of the cylinder: angles about pi (towards -x).
                let phi = std::f64::consts::PI + f64::from(a) * 0.07;
                let n = DVec3::new(phi.cos(), phi.sin(), 0.0);
                positions_m.push(DVec3::new(4.0, 0.0, z) + 0.3 * n);
                truth.push(n);
                times.push(0.01 * f64::from(k));
                positions_m.push(DVec3::new(f64::from(a) * 0.04, 3.0, z));
                truth.push(DVec3::new(0.0, -1.0, 0.0));
                times.push(0.01 * f64::from(k));
            }
        }
        let chunk = PointChunk { positions_m, gps_time_s: Some(times), ..PointChunk::default() };
        let buffered = BufferedChunk::new(&chunk);
        let trajectory = Trajectory::new(vec![-10.0, 10.0], vec![Pose::IDENTITY, Pose::IDENTITY]).unwrap();
        let scanner = ScannerPath { trajectory: &trajectory, lever_arm_m: DVec3::ZERO };
        let normals = chunk_normals(&[&buffered], 0, &scanner);
        let mut found = 0;
        for (j, n) in normals.iter().enumerate() {
            if *n == DVec3::ZERO {
                continue;
            }
            found += 1;
            let want = truth[buffered.binned.order[j]];
            assert!(n.dot(want) > 20f64.to_radians().cos(), "point {j}: {n} vs {want}");
        }
        assert!(found * 10 >= normals.len() * 9, "{found} of {} normals", normals.len());
        let front = buffered.binned.order.iter().position(|&i| i == 20 * 2).unwrap();
        let p = buffered.binned.positions_m[front];
        assert!(!faces_away(normals[front], p, DVec3::new(-2.0, 0.0, 1.0), 0.0));
        assert!(faces_away(normals[front], p, DVec3::new(10.0, 0.0, 1.0), 0.0));
    }
}
