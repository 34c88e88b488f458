//! Back-face test for colorization: each point's surface normal by PCA of its neighbours scanned
//! within [`NORMAL_WINDOW_S`] of it, oriented towards the scanner at its time; a point whose normal faces away
//! from a camera is not visible to it (a pole's or trunk's far side, a box's side face behind its
//! front), whatever the depth map's tolerance.
//!
//! Chunk-independent: the neighbours are every buffered point within [`NORMAL_RADIUS_M`] and
//! [`NORMAL_WINDOW_S`] of the point (the colorize buffer holds more than that on either side), and
//! their moments are summed as integers (offsets quantised to 2^-16 m), so the sums, hence the
//! normals, are the same bits whatever the chunking or thread count.

use glam::DVec3;

use super::colorize_normal_grid::{map_neighbour_moments, Moments, NormalGrid};
pub use super::colorize_normal_grid::{NORMAL_RADIUS_M, NORMAL_WINDOW_S};
use super::colorize_occluders::BufferedChunk;
use crate::geometry::linalg::symmetric_eigen;
use crate::geometry::Pose;
use crate::trajectory::Trajectory;

/// Fewer neighbours (the point included) give no normal.
const MIN_NEIGHBOURS: i64 = 6;
/// The plane must be clear: middle eigenvalue at least this many times the smallest.
const MIN_EIGEN_RATIO: f64 = 4.0;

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

/// Unit normals (oriented towards the scanner at the point's time) of `context[at]`'s points in
/// its `binned` order; zero where there is none (no time, too few neighbours, not planar, no
/// scanner position). `context` must hold every point within [`NORMAL_WINDOW_S`] of the chunk.
/// Builds (once) the neighbour grid of each context chunk within the window.
pub fn chunk_normals(context: &[&BufferedChunk], at: usize, scanner: &ScannerPath<'_>) -> Vec<DVec3> {
    let Some(cur) = context.get(at) else { return Vec::new() };
    let n = cur.binned.positions_m.len();
    let (Some(times), Some((lo, hi))) = (cur.times_s.as_deref(), cur.span_s) else { return vec![DVec3::ZERO; n] };
    let grids: Vec<&NormalGrid> = context
        .iter()
        .filter(|c| c.span_s.is_some_and(|(clo, chi)| clo <= hi + NORMAL_WINDOW_S && chi >= lo - NORMAL_WINDOW_S))
        .filter_map(|c| c.normal_grid())
        .collect();
    let Some(queries) = cur.normal_grid() else { return vec![DVec3::ZERO; n] };
    let found = map_neighbour_moments(queries, &grids, &|j, m| {
        let (p, t) = (cur.binned.positions_m[j as usize], times[j as usize]);
        (j, normal_from_moments(m, p, t, scanner))
    });
    let mut normals = vec![DVec3::ZERO; n];
    for (j, normal) in found {
        normals[j as usize] = normal;
    }
    normals
}

/// The oriented PCA normal at `p` (time `t`) from its neighbourhood's integer moments `m` (zero:
/// too few neighbours, not planar, or no scanner position at `t`).
fn normal_from_moments(m: &Moments, p: DVec3, t: f64, scanner: &ScannerPath<'_>) -> DVec3 {
    let (count, s, ss) = (m.count, m.sum, m.products);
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
            let want = truth[buffered.binned.order[j] as usize];
            assert!(n.dot(want) > 20f64.to_radians().cos(), "point {j}: {n} vs {want}");
        }
        assert!(found * 10 >= normals.len() * 9, "{found} of {} normals", normals.len());
        let front = buffered.binned.order.iter().position(|&i| i == 20 * 2).unwrap();
        let p = buffered.binned.positions_m[front];
        assert!(!faces_away(normals[front], p, DVec3::new(-2.0, 0.0, 1.0), 0.0));
        assert!(faces_away(normals[front], p, DVec3::new(10.0, 0.0, 1.0), 0.0));
    }
}
