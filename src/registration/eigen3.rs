//! Closed-form eigen-decomposition of a symmetric 3x3 matrix (the PCA of a neighbourhood), with the
//! cyclic Jacobi solver of `linalg` as the fallback wherever the closed form is ill-conditioned.

use glam::DVec3;

use super::linalg::symmetric_eigen;

/// Eigenvalues (ascending) and the unit eigenvector of the smallest one, of symmetric `m`.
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
