//! Per-chunk normal-equation sums of ICP, combined in chunk order so results are thread-count
//! independent, and the interface of whatever computes them (CPU gather or GPU-resident reduce).

use glam::DVec3;

use crate::geometry::Pose;
use crate::Result;

/// What one pass accumulates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Accumulate {
    /// Point-to-plane normal equations.
    Plane,
    /// Horn's sums only (a point-to-point iteration).
    Horn,
    /// Horn's sums and the point-to-point `J^T J` (the final degeneracy check).
    HornAndJtj,
}

/// The centroid of a non-empty cloud (the anchor of every linearisation).
pub(crate) fn centroid(points_m: &[DVec3]) -> DVec3 {
    points_m.iter().fold(DVec3::ZERO, |a, &p| a + p) / points_m.len() as f64
}

/// Where an iteration's correspondences and sums come from: the CPU gather (`gather::CpuSums`) or
/// the GPU-resident `icp_reduce` (`gpu_icp`). `anchor_m` is always `pose * centroid(source)`.
pub(crate) trait IterationSums {
    fn sums(&self, pose: &Pose, anchor_m: DVec3, mode: Accumulate, huber_delta_m: Option<f64>) -> Result<Sums>;

    /// The smallest step `(metres, radians)` the sums resolve; convergence thresholds below it are
    /// raised to it (0 for f64 sums).
    fn resolution(&self) -> (f64, f64) {
        (0.0, 0.0)
    }
}

/// Partial sums of one chunk, all relative to the anchor `a` (the transformed source centroid).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Sums {
    pub count: usize,
    pub sum_sq_m2: f64,
    pub weight: f64,
    /// Upper triangle only (`j >= i`); [`Sums::jtj`] mirrors it.
    pub jtj_upper: [[f64; 6]; 6],
    pub jtr: [f64; 6],
    pub sum_p: DVec3,
    pub sum_q: DVec3,
    pub sum_pq: [[f64; 3]; 3],
}

impl Sums {
    pub fn add(&mut self, o: &Sums) {
        self.count += o.count;
        self.sum_sq_m2 += o.sum_sq_m2;
        self.weight += o.weight;
        for i in 0..6 {
            self.jtr[i] += o.jtr[i];
            for j in i..6 {
                self.jtj_upper[i][j] += o.jtj_upper[i][j];
            }
        }
        self.sum_p += o.sum_p;
        self.sum_q += o.sum_q;
        for i in 0..3 {
            for j in 0..3 {
                self.sum_pq[i][j] += o.sum_pq[i][j];
            }
        }
    }

    /// `J^T J += w J^T J`, `J^T r += w J^T r` for one row `J = [(p - a) x n, n]`.
    #[expect(clippy::needless_range_loop, reason = "i, j index the upper triangle of J^T J")]
    pub fn add_row(&mut self, p_rel: DVec3, n: DVec3, residual: f64, w: f64) {
        let jac = {
            let r = p_rel.cross(n);
            [r.x, r.y, r.z, n.x, n.y, n.z]
        };
        for i in 0..6 {
            let wi = w * jac[i];
            self.jtr[i] += wi * residual;
            for j in i..6 {
                self.jtj_upper[i][j] += wi * jac[j];
            }
        }
    }

    /// Point-to-point Horn sums `sum w p`, `sum w q`, `sum w p q^T`.
    pub fn add_pair(&mut self, p_rel: DVec3, q_rel: DVec3, w: f64) {
        self.sum_p += w * p_rel;
        self.sum_q += w * q_rel;
        for (row, pi) in self.sum_pq.iter_mut().zip(p_rel.to_array()) {
            for (cell, qj) in row.iter_mut().zip(q_rel.to_array()) {
                *cell += w * pi * qj;
            }
        }
    }

    /// The full symmetric `J^T W J`.
    #[expect(clippy::needless_range_loop, reason = "i, j mirror the upper triangle of J^T J")]
    pub fn jtj(&self) -> [[f64; 6]; 6] {
        let mut m = self.jtj_upper;
        for i in 0..6 {
            for j in 0..i {
                m[i][j] = m[j][i];
            }
        }
        m
    }
}
