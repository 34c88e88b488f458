//! OpenCV's fisheye (Kannala-Brandt) distortion, `theta_d = theta (1 + k1 theta^2 + ... + k4 theta^8)`.

use glam::{DVec2, DVec3};
use serde::{Deserialize, Serialize};

use super::domain::first_fold;
use crate::{Error, Result};

/// Largest off-axis angle a fisheye camera accepts, radians (89.9 degrees).
pub const FISHEYE_MAX_THETA_RAD: f64 = 89.9 * std::f64::consts::PI / 180.0;

/// Below this normalized radius OpenCV's fisheye projection leaves the point undistorted.
const FISHEYE_AXIS_RADIUS: f64 = 1e-8;

/// Kannala-Brandt coefficients as in `cv2.fisheye.projectPoints` (no skew).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct KannalaBrandt {
    /// theta^3 coefficient.
    pub k1: f64,
    /// theta^5 coefficient.
    pub k2: f64,
    /// theta^7 coefficient.
    pub k3: f64,
    /// theta^9 coefficient.
    pub k4: f64,
}

impl KannalaBrandt {
    /// The four coefficients `k1..k4`, OpenCV's order.
    pub fn to_opencv(&self) -> [f64; 4] {
        [self.k1, self.k2, self.k3, self.k4]
    }

    /// Distorted angle `theta_d` of the off-axis angle `theta_rad`.
    pub fn theta_d(&self, theta_rad: f64) -> f64 {
        let t2 = theta_rad * theta_rad;
        theta_rad * (1.0 + t2 * (self.k1 + t2 * (self.k2 + t2 * (self.k3 + t2 * self.k4))))
    }

    /// Whether `theta_d` is still increasing at `theta_rad`.
    fn theta_d_increasing(&self, theta_rad: f64) -> bool {
        let t2 = theta_rad * theta_rad;
        1.0 + t2 * (3.0 * self.k1 + t2 * (5.0 * self.k2 + t2 * (7.0 * self.k3 + t2 * 9.0 * self.k4))) > 0.0
    }

    /// The smallest off-axis angle where `theta_d` stops increasing, capped at
    /// [`FISHEYE_MAX_THETA_RAD`].
    pub fn max_theta_rad(&self) -> f64 {
        first_fold(|t| self.theta_d_increasing(t), FISHEYE_MAX_THETA_RAD)
    }

    /// Distorted normalized coordinates of undistorted ones `(x/z, y/z)`, as
    /// `cv2.fisheye.projectPoints`.
    pub fn distort(&self, normalized: DVec2) -> DVec2 {
        let r = normalized.length();
        if r > FISHEYE_AXIS_RADIUS {
            normalized * (self.theta_d(r.atan()) / r)
        } else {
            normalized
        }
    }

    /// The unit ray (camera frame, z forward) of distorted normalized coordinates, with the angle
    /// found by bisection on `[0, max_theta_rad]` where `theta_d` increases; an error when the point
    /// lies beyond `theta_d(max_theta_rad)`.
    pub fn undistort_to_ray(&self, distorted: DVec2, max_theta_rad: f64) -> Result<DVec3> {
        let target = distorted.length();
        if target <= FISHEYE_AXIS_RADIUS {
            return Ok(distorted.extend(1.0).normalize());
        }
        let reach = self.theta_d(max_theta_rad);
        if target > reach * (1.0 + 1e-12) {
            return Err(Error::InvalidInput(format!(
                "distorted normalized point ({}, {}) lies beyond the fisheye model's domain \
                 (theta_d {target} > {reach} at {max_theta_rad} rad)",
                distorted.x, distorted.y
            )));
        }
        let (mut low, mut high) = (0.0, max_theta_rad);
        for _ in 0..200 {
            let mid = 0.5 * (low + high);
            if mid <= low || mid >= high {
                break;
            }
            if self.theta_d(mid) < target {
                low = mid;
            } else {
                high = mid;
            }
        }
        let theta = 0.5 * (low + high);
        let (sin, cos) = theta.sin_cos();
        let xy = distorted * (sin / target);
        Ok(DVec3::new(xy.x, xy.y, cos))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn max_theta_finds_the_fold_and_caps_at_89_9_deg() {
        // theta_d = theta - 0.5 theta^3 stops increasing where 1 - 1.5 theta^2 = 0.
        let fold = KannalaBrandt { k1: -0.5, ..Default::default() }.max_theta_rad();
        assert!((fold - 1.0 / 1.5_f64.sqrt()).abs() < 1e-12, "k1 = -0.5: {fold}");
        assert_eq!(KannalaBrandt::default().max_theta_rad(), FISHEYE_MAX_THETA_RAD);
    }

    #[test]
    fn undistort_to_ray_inverts_distort() {
        let d = KannalaBrandt { k1: -0.12, k2: 0.05, k3: -0.02, k4: 0.003 };
        for normalized in [DVec2::new(1e-9, 0.0), DVec2::new(0.4, -0.7), DVec2::new(-30.0, 12.0)] {
            let ray = d.undistort_to_ray(d.distort(normalized), d.max_theta_rad()).unwrap();
            let back = DVec2::new(ray.x / ray.z, ray.y / ray.z);
            assert!((back - normalized).length() < 1e-9 * (1.0 + normalized.length()), "{back}");
        }
    }
}
