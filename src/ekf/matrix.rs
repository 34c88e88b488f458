//! Fixed-size dense matrices as row-major arrays: the few products the error-state filter needs.

use glam::{DMat3, DVec3};

/// An `R x C` matrix, row-major (`m[row][col]`).
pub type Mat<const R: usize, const C: usize> = [[f64; C]; R];

/// The zero matrix.
pub fn zeros<const R: usize, const C: usize>() -> Mat<R, C> {
    [[0.0; C]; R]
}

/// The identity.
pub fn identity<const N: usize>() -> Mat<N, N> {
    let mut m = zeros::<N, N>();
    for (i, row) in m.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    m
}

/// `a * b`.
pub fn mul<const R: usize, const K: usize, const C: usize>(a: &Mat<R, K>, b: &Mat<K, C>) -> Mat<R, C> {
    let mut out = zeros::<R, C>();
    for (out_row, a_row) in out.iter_mut().zip(a) {
        for (&a_ik, b_row) in a_row.iter().zip(b) {
            if a_ik != 0.0 {
                for (o, &b_kj) in out_row.iter_mut().zip(b_row) {
                    *o += a_ik * b_kj;
                }
            }
        }
    }
    out
}

/// `a^T`.
pub fn transpose<const R: usize, const C: usize>(a: &Mat<R, C>) -> Mat<C, R> {
    std::array::from_fn(|i| std::array::from_fn(|j| a[j][i]))
}

/// `a + b`.
pub fn add<const R: usize, const C: usize>(a: &Mat<R, C>, b: &Mat<R, C>) -> Mat<R, C> {
    std::array::from_fn(|i| std::array::from_fn(|j| a[i][j] + b[i][j]))
}

/// `a * v`.
pub fn mul_vec<const R: usize, const C: usize>(a: &Mat<R, C>, v: &[f64; C]) -> [f64; R] {
    std::array::from_fn(|i| a[i].iter().zip(v).map(|(x, y)| x * y).sum())
}

/// `v^T a v` (a quadratic form).
pub fn quadratic_form<const N: usize>(a: &Mat<N, N>, v: &[f64; N]) -> f64 {
    mul_vec(a, v).iter().zip(v).map(|(x, y)| x * y).sum()
}

/// `(a + a^T) / 2`: keeps a covariance exactly symmetric against rounding.
pub fn symmetrize<const N: usize>(a: &Mat<N, N>) -> Mat<N, N> {
    std::array::from_fn(|i| std::array::from_fn(|j| 0.5 * (a[i][j] + a[j][i])))
}

/// Write the 3x3 block at (`row`, `col`).
pub fn set_block3<const R: usize, const C: usize>(m: &mut Mat<R, C>, row: usize, col: usize, b: &DMat3) {
    for i in 0..3 {
        for j in 0..3 {
            // glam is column-major: element (i, j) is column j's i-th entry.
            m[row + i][col + j] = b.col(j)[i];
        }
    }
}

/// The 3x3 block at (`row`, `col`).
pub fn block3<const R: usize, const C: usize>(m: &Mat<R, C>, row: usize, col: usize) -> DMat3 {
    DMat3::from_cols_array_2d(&std::array::from_fn(|j| std::array::from_fn(|i| m[row + i][col + j])))
}

/// The skew-symmetric matrix `[v]x` with `[v]x w = v x w`.
pub fn skew(v: DVec3) -> DMat3 {
    DMat3::from_cols(DVec3::new(0.0, v.z, -v.y), DVec3::new(-v.z, 0.0, v.x), DVec3::new(v.y, -v.x, 0.0))
}

/// The inverse of a symmetric positive-definite matrix by Cholesky (`a = L L^T`); None when `a` is
/// not positive definite (or not finite).
#[expect(clippy::needless_range_loop, reason = "row/column index notation mirrors the Cholesky recurrences")]
pub fn spd_inverse<const N: usize>(a: &Mat<N, N>) -> Option<Mat<N, N>> {
    let mut l = zeros::<N, N>();
    for i in 0..N {
        for j in 0..=i {
            let s: f64 = (0..j).map(|k| l[i][k] * l[j][k]).sum();
            if i == j {
                let d = a[i][i] - s;
                if !(d > 0.0 && d.is_finite()) {
                    return None;
                }
                l[i][j] = d.sqrt();
            } else {
                l[i][j] = (a[i][j] - s) / l[j][j];
            }
        }
    }
    // Columns of L^-1 by forward substitution, then a^-1 = L^-T L^-1.
    let mut l_inv = zeros::<N, N>();
    for c in 0..N {
        for i in c..N {
            let s: f64 = (c..i).map(|k| l[i][k] * l_inv[k][c]).sum();
            l_inv[i][c] = (if i == c { 1.0 } else { 0.0 } - s) / l[i][i];
        }
    }
    Some(mul(&transpose(&l_inv), &l_inv))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spd_inverse_times_matrix_is_identity() {
        let b: Mat<4, 4> = [[2.0, 0.3, 0.0, 1.0], [0.1, 3.0, 0.2, 0.0], [0.0, 0.5, 1.5, 0.2], [0.4, 0.0, 0.1, 2.5]];
        let a = mul(&b, &transpose(&b));
        let inv = spd_inverse(&a).expect("positive definite");
        let e = mul(&a, &inv);
        for (i, row) in e.iter().enumerate() {
            for (j, &x) in row.iter().enumerate() {
                assert!((x - if i == j { 1.0 } else { 0.0 }).abs() < 1e-12, "({i},{j}) = {x}");
            }
        }
        assert!(spd_inverse(&[[1.0, 2.0], [2.0, 1.0]]).is_none(), "indefinite");
    }

    #[test]
    fn blocks_and_skew_follow_glam() {
        let r = DMat3::from_rotation_z(0.3) * DMat3::from_rotation_x(0.2);
        let mut m = zeros::<6, 6>();
        set_block3(&mut m, 3, 0, &r);
        assert_eq!(block3(&m, 3, 0), r);
        let v = DVec3::new(1.0, -2.0, 0.5);
        let w = DVec3::new(0.3, 0.7, -1.1);
        let x = mul_vec(&m, &[w.x, w.y, w.z, 0.0, 0.0, 0.0]);
        assert!((DVec3::new(x[3], x[4], x[5]) - r * w).length() < 1e-15);
        assert!((skew(v) * w - v.cross(w)).length() < 1e-15);
    }
}
