//! OpenCV's Brown-Conrady distortion (radial rational k1..k6, tangential p1, p2) and its inverse.

use glam::{DMat2, DVec2};
use serde::{Deserialize, Serialize};

use super::domain::first_fold;
use crate::{Error, Result};

/// Largest normalized radius a pinhole camera accepts (about 84.3 degrees off-axis).
pub const PINHOLE_MAX_NORMALIZED_RADIUS: f64 = 10.0;

/// Residual (normalized image units) at which [`BrownConrady::undistort`] stops, scaled by
/// `1 + |distorted|`; 1e-13 is below 1e-9 px for focal lengths under 10,000 px.
const UNDISTORT_TOLERANCE: f64 = 1e-13;

/// Newton iterations [`BrownConrady::undistort`] allows before it reports non-convergence.
const UNDISTORT_MAX_ITERATIONS: usize = 100;

/// OpenCV distortion coefficients, as in `cv2.projectPoints`: with `x, y` the normalized coordinates
/// and `r2 = x^2 + y^2`,
/// `radial = (1 + k1 r2 + k2 r2^2 + k3 r2^3) / (1 + k4 r2 + k5 r2^2 + k6 r2^3)`,
/// `x_d = x radial + 2 p1 x y + p2 (r2 + 2 x^2)`, `y_d = y radial + p1 (r2 + 2 y^2) + 2 p2 x y`.
/// The thin-prism (s1..s4) and tilted-sensor (tau_x, tau_y) terms are not supported.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct BrownConrady {
    /// Radial, r^2 term of the numerator.
    pub k1: f64,
    /// Radial, r^4 term of the numerator.
    pub k2: f64,
    /// Tangential (decentering), OpenCV's p1.
    pub p1: f64,
    /// Tangential (decentering), OpenCV's p2.
    pub p2: f64,
    /// Radial, r^6 term of the numerator.
    pub k3: f64,
    /// Radial, r^2 term of the denominator (rational model).
    pub k4: f64,
    /// Radial, r^4 term of the denominator.
    pub k5: f64,
    /// Radial, r^6 term of the denominator.
    pub k6: f64,
}

impl BrownConrady {
    /// From OpenCV's coefficient vector `k1, k2, p1, p2[, k3[, k4, k5, k6]]` (4, 5 or 8 values);
    /// other lengths and non-finite values are [`Error::InvalidInput`].
    pub fn from_opencv(coeffs: &[f64]) -> Result<Self> {
        if !matches!(coeffs.len(), 4 | 5 | 8) {
            return Err(Error::InvalidInput(format!(
                "OpenCV distortion needs 4, 5 or 8 coefficients (k1, k2, p1, p2[, k3[, k4, k5, k6]]), \
                 got {}",
                coeffs.len()
            )));
        }
        if let Some(i) = coeffs.iter().position(|c| !c.is_finite()) {
            return Err(Error::InvalidInput(format!("OpenCV distortion coefficient {i} is {}", coeffs[i])));
        }
        let at = |i: usize| coeffs.get(i).copied().unwrap_or(0.0);
        Ok(Self { k1: at(0), k2: at(1), p1: at(2), p2: at(3), k3: at(4), k4: at(5), k5: at(6), k6: at(7) })
    }

    /// The 8 coefficients in OpenCV order `k1, k2, p1, p2, k3, k4, k5, k6`.
    pub fn to_opencv(&self) -> [f64; 8] {
        [self.k1, self.k2, self.p1, self.p2, self.k3, self.k4, self.k5, self.k6]
    }

    /// Numerator, denominator and their derivatives with respect to `r2`.
    fn radial_parts(&self, r2: f64) -> (f64, f64, f64, f64) {
        let num = 1.0 + r2 * (self.k1 + r2 * (self.k2 + r2 * self.k3));
        let den = 1.0 + r2 * (self.k4 + r2 * (self.k5 + r2 * self.k6));
        let dnum = self.k1 + r2 * (2.0 * self.k2 + r2 * 3.0 * self.k3);
        let dden = self.k4 + r2 * (2.0 * self.k5 + r2 * 3.0 * self.k6);
        (num, den, dnum, dden)
    }

    /// Distorted normalized coordinates of undistorted ones, exactly as `cv2.projectPoints`.
    pub fn distort(&self, normalized: DVec2) -> DVec2 {
        let (x, y) = (normalized.x, normalized.y);
        let r2 = x * x + y * y;
        let (num, den, _, _) = self.radial_parts(r2);
        let radial = num / den;
        DVec2::new(
            x * radial + 2.0 * self.p1 * x * y + self.p2 * (r2 + 2.0 * x * x),
            y * radial + self.p1 * (r2 + 2.0 * y * y) + 2.0 * self.p2 * x * y,
        )
    }

    /// Jacobian of [`Self::distort`] (columns: derivatives by x and by y).
    fn distort_jacobian(&self, normalized: DVec2) -> DMat2 {
        let (x, y) = (normalized.x, normalized.y);
        let r2 = x * x + y * y;
        let (num, den, dnum, dden) = self.radial_parts(r2);
        let radial = num / den;
        let dradial = (dnum * den - num * dden) / (den * den);
        let cross = 2.0 * x * y * dradial + 2.0 * self.p1 * x + 2.0 * self.p2 * y;
        DMat2::from_cols(
            DVec2::new(radial + 2.0 * x * x * dradial + 2.0 * self.p1 * y + 6.0 * self.p2 * x, cross),
            DVec2::new(cross, radial + 2.0 * y * y * dradial + 6.0 * self.p1 * y + 2.0 * self.p2 * x),
        )
    }

    /// Distorted radius `r * radial(r^2)` of the radial part alone.
    fn distorted_radius(&self, r: f64) -> f64 {
        let (num, den, _, _) = self.radial_parts(r * r);
        r * num / den
    }

    /// Whether `r * radial(r^2)` is still increasing at `r` with a positive denominator:
    /// `d/dr [r N/D] = (N D + 2 r^2 (N' D - N D')) / D^2` with `'` the derivative by `r^2`.
    fn radius_increasing(&self, r: f64) -> bool {
        let r2 = r * r;
        let (num, den, dnum, dden) = self.radial_parts(r2);
        den > 0.0 && num * den + 2.0 * r2 * (dnum * den - num * dden) > 0.0
    }

    /// The smallest normalized radius where the radial distortion stops increasing (folds back) or
    /// its rational denominator reaches 0, capped at [`PINHOLE_MAX_NORMALIZED_RADIUS`]. Tangential
    /// terms are not considered.
    pub fn max_normalized_radius(&self) -> f64 {
        first_fold(|r| self.radius_increasing(r), PINHOLE_MAX_NORMALIZED_RADIUS)
    }

    /// Undistorted normalized coordinates of distorted ones, within `max_radius`: a radial-only
    /// bisection for the start, then damped Newton on the full model. An error when Newton does not
    /// converge or the solution lies beyond `max_radius` (no in-domain point distorts there).
    pub fn undistort(&self, distorted: DVec2, max_radius: f64) -> Result<DVec2> {
        let distorted_r = distorted.length();
        let tolerance = UNDISTORT_TOLERANCE * (1.0 + distorted_r);
        let mut point = if distorted_r > 0.0 {
            distorted * (self.radial_inverse(distorted_r, max_radius) / distorted_r)
        } else {
            distorted
        };
        let mut residual = self.distort(point) - distorted;
        let mut iterations = 0;
        while residual.length() > tolerance {
            iterations += 1;
            if iterations > UNDISTORT_MAX_ITERATIONS {
                return Err(Error::Degenerate(format!(
                    "Brown-Conrady undistortion of ({}, {}) did not converge in \
                     {UNDISTORT_MAX_ITERATIONS} iterations (residual {:e})",
                    distorted.x,
                    distorted.y,
                    residual.length()
                )));
            }
            let jacobian = self.distort_jacobian(point);
            let det = jacobian.determinant();
            if det.abs() < 1e-300 || !det.is_finite() {
                return Err(Error::Degenerate(format!(
                    "Brown-Conrady undistortion of ({}, {}): singular Jacobian",
                    distorted.x, distorted.y
                )));
            }
            let mut step = jacobian.inverse() * residual;
            // Backtrack until the residual shrinks, so Newton cannot jump across the fold.
            loop {
                let candidate = point - step;
                let candidate_residual = self.distort(candidate) - distorted;
                if candidate_residual.length() < residual.length() || step.length() < 1e-300 {
                    point = candidate;
                    residual = candidate_residual;
                    break;
                }
                step *= 0.5;
            }
        }
        if point.length() > max_radius * (1.0 + 1e-12) {
            return Err(Error::InvalidInput(format!(
                "distorted normalized point ({}, {}) has no undistorted point within the model's \
                 domain (radius {} > {max_radius})",
                distorted.x,
                distorted.y,
                point.length()
            )));
        }
        Ok(point)
    }

    /// The radius in `[0, max_radius]` whose radial-only distorted radius is closest to
    /// `distorted_r` (bisection: the curve increases there).
    fn radial_inverse(&self, distorted_r: f64, max_radius: f64) -> f64 {
        let (mut low, mut high) = (0.0, max_radius);
        if self.distorted_radius(high) <= distorted_r {
            return high;
        }
        for _ in 0..200 {
            let mid = 0.5 * (low + high);
            if mid <= low || mid >= high {
                break;
            }
            if self.distorted_radius(mid) < distorted_r {
                low = mid;
            } else {
                high = mid;
            }
        }
        0.5 * (low + high)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jacobian_matches_finite_differences() {
        let d = BrownConrady::from_opencv(&[2.65, 1.35, -4e-4, 2e-4, 0.06, 3.02, 2.11, 0.31]).unwrap();
        let h = 1e-6;
        for p in [DVec2::new(0.3, -0.2), DVec2::new(-0.9, 0.7), DVec2::new(1.5, 0.1)] {
            let j = d.distort_jacobian(p);
            let dx = (d.distort(p + DVec2::X * h) - d.distort(p - DVec2::X * h)) / (2.0 * h);
            let dy = (d.distort(p + DVec2::Y * h) - d.distort(p - DVec2::Y * h)) / (2.0 * h);
            assert!((j.x_axis - dx).abs().max_element() < 1e-7, "{p}: {j} vs {dx}");
            assert!((j.y_axis - dy).abs().max_element() < 1e-7, "{p}: {j} vs {dy}");
        }
    }

    #[test]
    fn undistort_inverts_distort_inside_the_domain() {
        let d = BrownConrady::from_opencv(&[-0.45, 0.25, 2e-3, -1.5e-3, -0.08]).unwrap();
        let r_max = d.max_normalized_radius();
        for p in [DVec2::ZERO, DVec2::new(0.5, -0.3), DVec2::new(0.0, 0.99 * r_max)] {
            let back = d.undistort(d.distort(p), r_max).unwrap();
            assert!((back - p).length() < 1e-12, "{p} -> {back}");
        }
    }

    #[test]
    fn max_normalized_radius_finds_the_fold_or_the_pole() {
        // r_d = r - 0.3 r^3 stops increasing where 1 - 0.9 r^2 = 0.
        let fold = BrownConrady { k1: -0.3, ..Default::default() }.max_normalized_radius();
        assert!((fold - 1.0 / 0.9_f64.sqrt()).abs() < 1e-9, "k1 = -0.3: {fold}");
        // The rational denominator 1 - 0.5 r^2 reaches 0 at r = sqrt(2) before any fold.
        let pole = BrownConrady { k4: -0.5, ..Default::default() }.max_normalized_radius();
        assert!((pole - 2.0_f64.sqrt()).abs() < 1e-9, "k4 = -0.5: {pole}");
        let none = BrownConrady::default().max_normalized_radius();
        assert_eq!(none, PINHOLE_MAX_NORMALIZED_RADIUS);
        // 1 - 0.84 s + 0.45 s^2 has no real root: never folds.
        let kitti_like = BrownConrady { k1: -0.28, k2: 0.09, ..Default::default() };
        assert_eq!(kitti_like.max_normalized_radius(), PINHOLE_MAX_NORMALIZED_RADIUS);
    }
}
