//! Small dense f64 linear algebra: the symmetric Jacobi eigen-solver, the closed-form 3x3 PCA, a
//! truncated PSD solve and Horn's quaternion fit (registration, evaluation and odometry share them).

use glam::{DQuat, DVec3};

/// Eigen-decomposition of a symmetric `N x N` matrix by cyclic Jacobi rotations.
///
/// Returns eigenvalues in ascending order and the matching unit eigenvectors (`vectors[k]` belongs to
/// `values[k]`). Deterministic: a fixed sweep order and a fixed sweep limit.
#[expect(clippy::needless_range_loop, reason = "row/column index notation mirrors the Jacobi algorithm")]
pub fn symmetric_eigen<const N: usize>(matrix: &[[f64; N]; N]) -> ([f64; N], [[f64; N]; N]) {
    let mut a = *matrix;
    let mut v = [[0.0; N]; N];
    for (i, row) in v.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    let scale: f64 = a.iter().flatten().map(|x| x * x).sum::<f64>().sqrt();
    for _sweep in 0..64 {
        let off: f64 = (0..N).flat_map(|p| ((p + 1)..N).map(move |q| (p, q))).map(|(p, q)| a[p][q] * a[p][q]).sum();
        if off.sqrt() <= 1e-15 * scale || scale == 0.0 || !off.is_finite() {
            break;
        }
        for p in 0..N {
            for q in (p + 1)..N {
                if a[p][q] == 0.0 {
                    continue;
                }
                // Rotation angle that zeroes a[p][q] (Golub & Van Loan, Alg. 8.4.1):
                // theta = (a_qq - a_pp) / (2 a_pq), t = sign(theta) / (|theta| + sqrt(theta^2 + 1)).
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..N {
                    let (akp, akq) = (a[k][p], a[k][q]);
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for k in 0..N {
                    let (apk, aqk) = (a[p][k], a[q][k]);
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
                for row in v.iter_mut() {
                    let (vkp, vkq) = (row[p], row[q]);
                    row[p] = c * vkp - s * vkq;
                    row[q] = s * vkp + c * vkq;
                }
            }
        }
    }
    let mut order: [usize; N] = std::array::from_fn(|i| i);
    order.sort_by(|&i, &j| a[i][i].total_cmp(&a[j][j]).then(i.cmp(&j)));
    let values = std::array::from_fn(|k| a[order[k]][order[k]]);
    let vectors = std::array::from_fn(|k| std::array::from_fn(|r| v[r][order[k]]));
    (values, vectors)
}

/// Solve `H x = b` for symmetric positive semi-definite `H` by its eigen-decomposition, dropping
/// directions whose eigenvalue is below `relative_floor * max_eigenvalue` (a truncated pseudo-inverse,
/// so an unconstrained direction gets a zero step instead of a NaN). Returns `(x, smallest eigenvalue)`.
pub fn solve_psd<const N: usize>(h: &[[f64; N]; N], b: &[f64; N], relative_floor: f64) -> ([f64; N], f64) {
    let (values, vectors) = symmetric_eigen(h);
    let max = values[N - 1].max(0.0);
    let mut x = [0.0; N];
    for k in 0..N {
        if values[k] > relative_floor * max && values[k] > 0.0 {
            // x = sum_k v_k (v_k . b) / lambda_k
            let coefficient = vectors[k].iter().zip(b).map(|(v, b)| v * b).sum::<f64>() / values[k];
            for (xi, vi) in x.iter_mut().zip(&vectors[k]) {
                *xi += coefficient * vi;
            }
        }
    }
    (x, values[0])
}

/// Horn's closed-form absolute orientation (Horn 1987, J. Opt. Soc. Am. A 4(4)):
/// the rotation `r` minimising `sum |r * (p_i - p̄) - (q_i - q̄)|^2` is the eigenvector of the
/// largest eigenvalue of the 4x4 matrix N built from `cross_covariance = sum (p_i - p̄)(q_i - q̄)^T`
/// (Horn section 4, "the symmetric matrix N"), with `cross[i][j] = S_ij = sum p_i q_j`.
pub fn horn_rotation(cross: &[[f64; 3]; 3]) -> DQuat {
    let s = cross;
    let (sxx, sxy, sxz) = (s[0][0], s[0][1], s[0][2]);
    let (syx, syy, syz) = (s[1][0], s[1][1], s[1][2]);
    let (szx, szy, szz) = (s[2][0], s[2][1], s[2][2]);
    let n = [
        [sxx + syy + szz, syz - szy, szx - sxz, sxy - syx],
        [syz - szy, sxx - syy - szz, sxy + syx, szx + sxz],
        [szx - sxz, sxy + syx, -sxx + syy - szz, syz + szy],
        [sxy - syx, szx + sxz, syz + szy, -sxx - syy + szz],
    ];
    let (_, vectors) = symmetric_eigen(&n);
    let q = vectors[3];
    let quat = DQuat::from_xyzw(q[1], q[2], q[3], q[0]);
    if quat.is_finite() && quat.length_squared() > 0.5 {
        quat.normalize()
    } else {
        DQuat::IDENTITY
    }
}

/// Rotation from an axis-angle vector (Rodrigues), identity for a zero or non-finite vector.
pub fn rotation_from_rotvec(omega_rad: DVec3) -> DQuat {
    let angle = omega_rad.length();
    if angle > 0.0 && angle.is_finite() {
        DQuat::from_axis_angle(omega_rad / angle, angle)
    } else {
        DQuat::IDENTITY
    }
}

/// Eigenvalues (ascending) and the unit eigenvector of the smallest one, of symmetric 3x3 `m`
/// (the PCA of a neighbourhood), in closed form with [`symmetric_eigen`] as the fallback.
///
/// Eigenvalues by the trigonometric solution of the characteristic cubic (Smith 1961, CACM 4(4)):
/// with `q = tr(A)/3`, `p = sqrt(tr((A - qI)^2)/6)`, `B = (A - qI)/p`, `r = det(B)/2` and
/// `phi = acos(r)/3`, the eigenvalues are `q + 2p cos(phi + 2 pi k/3)`. The smallest one's
/// eigenvector spans the null space of `A - l0 I`: the largest cross product of two of its rows.
/// Where `l0` is not well separated from `l1` (relative gap below 1e-6, where that cross product
/// loses its digits) or the input is not finite, the Jacobi solver answers instead.
pub fn smallest_eigenvector(m: &[[f64; 3]; 3]) -> ([f64; 3], DVec3) {
    let jacobi = || {
        let (values, vectors) = symmetric_eigen(m);
        (values, DVec3::from_array(vectors[0]))
    };
    let off_sq = m[0][1] * m[0][1] + m[0][2] * m[0][2] + m[1][2] * m[1][2];
    let q = (m[0][0] + m[1][1] + m[2][2]) / 3.0;
    let (d0, d1, d2) = (m[0][0] - q, m[1][1] - q, m[2][2] - q);
    let p = ((d0 * d0 + d1 * d1 + d2 * d2 + 2.0 * off_sq) / 6.0).sqrt();
    if !(p.is_finite() && q.is_finite()) || p == 0.0 || off_sq == 0.0 {
        return jacobi();
    }
    let b =
        [[d0 / p, m[0][1] / p, m[0][2] / p], [m[1][0] / p, d1 / p, m[1][2] / p], [m[2][0] / p, m[2][1] / p, d2 / p]];
    let det = b[0][0] * (b[1][1] * b[2][2] - b[1][2] * b[2][1]) - b[0][1] * (b[1][0] * b[2][2] - b[1][2] * b[2][0])
        + b[0][2] * (b[1][0] * b[2][1] - b[1][1] * b[2][0]);
    let phi = (det / 2.0).clamp(-1.0, 1.0).acos() / 3.0;
    let largest = q + 2.0 * p * phi.cos();
    let smallest = q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos();
    let middle = 3.0 * q - largest - smallest;
    let separated = middle - smallest > 1e-6 * (largest - smallest).abs();
    if !separated {
        return jacobi();
    }
    let rows = [0, 1, 2].map(|i| {
        DVec3::new(m[i][0], m[i][1], m[i][2])
            - DVec3::from_array([0, 1, 2].map(|j| if i == j { smallest } else { 0.0 }))
    });
    let candidates = [rows[0].cross(rows[1]), rows[0].cross(rows[2]), rows[1].cross(rows[2])];
    let best =
        candidates.into_iter().fold(DVec3::ZERO, |a, c| if c.length_squared() > a.length_squared() { c } else { a });
    let scale = rows.iter().map(|r| r.length_squared()).fold(0.0, f64::max);
    let well_conditioned = best.length_squared() > 1e-24 * scale * scale;
    if !well_conditioned {
        return jacobi();
    }
    ([smallest, middle, largest], best.normalize())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eigen_of_diagonalised_matrix() {
        let m = [[4.0, 1.0, 0.0], [1.0, 3.0, 0.5], [0.0, 0.5, 1.0]];
        let (values, vectors) = symmetric_eigen(&m);
        for k in 0..3 {
            for r in 0..3 {
                let mv: f64 = (0..3).map(|c| m[r][c] * vectors[k][c]).sum();
                assert!((mv - values[k] * vectors[k][r]).abs() < 1e-12);
            }
        }
        assert!(values[0] <= values[1] && values[1] <= values[2]);
    }

    #[test]
    fn horn_recovers_rotation() {
        let r = DQuat::from_euler(glam::EulerRot::ZYX, 0.4, -0.3, 0.2);
        let pts = [DVec3::X, DVec3::Y, DVec3::Z, DVec3::new(1.0, 2.0, -1.0)];
        let mut s = [[0.0; 3]; 3];
        for p in pts {
            let q = r * p;
            for i in 0..3 {
                for j in 0..3 {
                    s[i][j] += p[i] * q[j];
                }
            }
        }
        let got = horn_rotation(&s);
        assert!(got.angle_between(r) < 1e-10);
    }

    /// Deterministic pseudo-random symmetric matrices, incl. nearly planar (one tiny eigenvalue).
    fn matrices() -> Vec<[[f64; 3]; 3]> {
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        (0..2000)
            .map(|k| {
                let axes = glam::DQuat::from_euler(glam::EulerRot::ZYX, next() * 6.0, next() * 3.0, next() * 6.0);
                let l = [10f64.powf(-8.0 * (next() + 0.5) * f64::from(k % 2)), 1.0 + next(), 3.0 + next()];
                let r = glam::DMat3::from_quat(axes);
                let d = glam::DMat3::from_diagonal(DVec3::from_array(l));
                let a = r * d * r.transpose();
                [0, 1, 2].map(|i| [0, 1, 2].map(|j| a.col(j)[i]))
            })
            .collect()
    }

    #[test]
    fn closed_form_matches_jacobi() {
        for m in matrices() {
            let (values, normal) = smallest_eigenvector(&m);
            let (jv, jvec) = symmetric_eigen(&m);
            for k in 0..3 {
                assert!((values[k] - jv[k]).abs() <= 1e-12 * jv[2].abs().max(1.0), "{values:?} vs {jv:?}");
            }
            let alignment = normal.dot(DVec3::from_array(jvec[0])).abs();
            assert!(alignment > 1.0 - 1e-10, "{alignment} for {m:?}");
        }
    }

    #[test]
    fn diagonal_and_degenerate_inputs_fall_back() {
        let (v, n) = smallest_eigenvector(&[[3.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 2.0]]);
        assert_eq!(v, [1.0, 2.0, 3.0]);
        assert!((n.abs() - DVec3::Y).length() < 1e-15);
        let (v, n) = smallest_eigenvector(&[[1.0, 1.0, 1.0]; 3]);
        assert!(v[0].abs() < 1e-12 && v[1].abs() < 1e-12 && (v[2] - 3.0).abs() < 1e-12, "{v:?}");
        assert!(n.is_finite() && (n.length() - 1.0).abs() < 1e-12);
        let (_, n) = smallest_eigenvector(&[[f64::NAN; 3]; 3]);
        assert!(!n.is_finite() || n.length() <= 1.0 + 1e-12);
    }
}
