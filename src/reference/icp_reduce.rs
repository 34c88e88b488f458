//! f64 oracle of `icp_reduce`: the packed ICP sums computed directly in f64, one correspondence after
//! another, from given inputs and correspondences, with a magnitude per column for error bounds.

use glam::{DMat3, DVec3};

use crate::kernels::icp_reduce::{IcpReduceMode, SUM_FLOATS};

/// One iteration's inputs in f64 (the kernel's f32 inputs promoted, in a test).
#[derive(Debug, Clone, Copy)]
pub struct IcpReduceInputsF64<'a> {
    /// Target points, target-local metres, by original index.
    pub target_local_m: &'a [DVec3],
    /// Target unit normals by original index (None = no normal).
    pub target_normals: &'a [Option<DVec3>],
    /// Source points minus the source centroid, source-frame metres.
    pub source_local_m: &'a [DVec3],
    /// Rotation `target_from_source`.
    pub rotation: DMat3,
    /// The anchor (moved source centroid), target-local metres.
    pub anchor_local_m: DVec3,
    /// What to sum.
    pub mode: IcpReduceMode,
    /// Huber threshold on the residual, metres; None = plain least squares.
    pub huber_delta_m: Option<f64>,
}

/// The sums in the kernel's packed column order (`kernels::icp_reduce::IcpSums`).
#[derive(Debug, Clone, PartialEq)]
pub struct IcpSumsF64 {
    /// Column values.
    pub values: [f64; SUM_FLOATS],
    /// Correspondences used.
    pub count: usize,
    /// Per column, `sum |term|` with every residual `r` replaced by `|r| + residual_floor_m`: an f32
    /// evaluation errs by a small multiple of f32 epsilon times this (a residual near zero still
    /// carries the absolute rounding of the positions it is the difference of).
    pub magnitude: [f64; SUM_FLOATS],
}

fn huber_weight(residual_abs_m: f64, delta_m: Option<f64>) -> f64 {
    match delta_m {
        Some(d) if residual_abs_m > d => d / residual_abs_m,
        _ => 1.0,
    }
}

/// Columns of the packed layout, written as index ranges over full matrices.
struct Accumulator {
    jtj: [[f64; 6]; 6],
    jtj_mag: [[f64; 6]; 6],
    jtr: [f64; 6],
    jtr_mag: [f64; 6],
    sum_sq: [f64; 2],
    weight: f64,
    sum_p: [DVec3; 2],
    sum_e: [DVec3; 2],
    sum_pp: [DMat3; 2],
    sum_pe: [DMat3; 2],
}

/// Outer product `a b^T` (`m.col(j)[i] = a_i b_j`).
fn outer(a: DVec3, b: DVec3) -> DMat3 {
    DMat3::from_cols(a * b.x, a * b.y, a * b.z)
}

impl Accumulator {
    /// Gauss-Newton row `J = [p x n, n]` for residual `r`, weight `w`.
    fn row(&mut self, p: DVec3, n: DVec3, r: f64, w: f64, floor_m: f64) {
        let c = p.cross(n);
        let jac = [c.x, c.y, c.z, n.x, n.y, n.z];
        for i in 0..6 {
            self.jtr[i] += w * jac[i] * r;
            self.jtr_mag[i] += (w * jac[i]).abs() * (r.abs() + floor_m);
            for j in 0..6 {
                self.jtj[i][j] += w * jac[i] * jac[j];
                self.jtj_mag[i][j] += (w * jac[i] * jac[j]).abs();
            }
        }
    }

    fn packed(&self) -> ([f64; SUM_FLOATS], [f64; SUM_FLOATS]) {
        let (mut v, mut m) = ([0.0; SUM_FLOATS], [0.0; SUM_FLOATS]);
        let mut k = 0;
        for i in 0..6 {
            for j in i..6 {
                (v[k], m[k]) = (self.jtj[i][j], self.jtj_mag[i][j]);
                k += 1;
            }
        }
        v[21..27].copy_from_slice(&self.jtr);
        m[21..27].copy_from_slice(&self.jtr_mag);
        (v[27], m[27]) = (self.sum_sq[0], self.sum_sq[1]);
        (v[28], m[28]) = (self.weight, self.weight);
        for i in 0..3 {
            (v[29 + i], m[29 + i]) = (self.sum_p[0][i], self.sum_p[1][i]);
            (v[32 + i], m[32 + i]) = (self.sum_e[0][i], self.sum_e[1][i]);
            for j in 0..3 {
                let (pe, pe_mag) = (self.sum_pe[0].col(j)[i], self.sum_pe[1].col(j)[i]);
                (v[41 + 3 * i + j], m[41 + 3 * i + j]) = (pe, pe_mag);
            }
        }
        let mut u = 35;
        for i in 0..3 {
            for j in i..3 {
                (v[u], m[u]) = (self.sum_pp[0].col(j)[i], self.sum_pp[1].col(j)[i]);
                u += 1;
            }
        }
        (v, m)
    }
}

/// The sums over `correspondences` (one target index or None per source point).
pub fn icp_reduce_f64(
    inputs: &IcpReduceInputsF64,
    correspondences: &[Option<u32>],
    residual_floor_m: f64,
) -> IcpSumsF64 {
    let mut acc = Accumulator {
        jtj: [[0.0; 6]; 6],
        jtj_mag: [[0.0; 6]; 6],
        jtr: [0.0; 6],
        jtr_mag: [0.0; 6],
        sum_sq: [0.0; 2],
        weight: 0.0,
        sum_p: [DVec3::ZERO; 2],
        sum_e: [DVec3::ZERO; 2],
        sum_pp: [DMat3::ZERO; 2],
        sum_pe: [DMat3::ZERO; 2],
    };
    let floor_m = residual_floor_m;
    let mut count = 0;
    for (&x, &hit) in inputs.source_local_m.iter().zip(correspondences) {
        let Some(index) = hit else { continue };
        let normal = inputs.target_normals[index as usize];
        if inputs.mode == IcpReduceMode::PointToPlane && normal.is_none() {
            continue;
        }
        // p = R x (about the anchor), moved = a + p, e = q - moved.
        let p = inputs.rotation * x;
        let e = inputs.target_local_m[index as usize] - (inputs.anchor_local_m + p);
        count += 1;
        acc.sum_sq[0] += e.length_squared();
        acc.sum_sq[1] += (e.length() + floor_m).powi(2);
        match (inputs.mode, normal) {
            (IcpReduceMode::PointToPlane, Some(n)) => {
                let r = -n.dot(e);
                let w = huber_weight(r.abs(), inputs.huber_delta_m);
                acc.weight += w;
                acc.row(p, n, r, w, floor_m);
            }
            _ => {
                let w = huber_weight(e.length(), inputs.huber_delta_m);
                acc.weight += w;
                let e_mag = e.abs() + DVec3::splat(floor_m);
                acc.sum_p[0] += w * p;
                acc.sum_p[1] += (w * p).abs();
                acc.sum_e[0] += w * e;
                acc.sum_e[1] += w * e_mag;
                acc.sum_pp[0] += outer(w * p, p);
                acc.sum_pp[1] += outer((w * p).abs(), p.abs());
                acc.sum_pe[0] += outer(w * p, e);
                acc.sum_pe[1] += outer((w * p).abs(), e_mag);
                if inputs.mode == IcpReduceMode::PointToPointWithJtj {
                    for (k, axis) in [DVec3::X, DVec3::Y, DVec3::Z].into_iter().enumerate() {
                        acc.row(p, axis, -e[k], w, floor_m);
                    }
                }
            }
        }
    }
    let (values, magnitude) = acc.packed();
    IcpSumsF64 { values, count, magnitude }
}
