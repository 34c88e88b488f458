//! A ground vehicle replaying a sampled path: positions and heading smoothed, resampled at 10 Hz
//! and interpolated by uniform cubic B-splines, so position is C2 and heading C1 (the IMU sees
//! continuous accelerations and yaw rates), plus a small roll/pitch sway.

use glam::{DQuat, DVec2, DVec3};

use super::interfaces::BodyMotion;
use super::path_source::PathSamples;
use crate::geometry::{enu_from_ned, quat_from_roll_pitch_heading_rad, Pose};

/// Spacing of the B-spline control points, seconds.
const CONTROL_DT_S: f64 = 0.1;
/// Control points added at each end by constant-velocity extrapolation.
const PAD: usize = 3;

/// Smoothing and mounting of a path replay.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathMotionOptions {
    /// Gaussian smoothing of the samples (1 sigma, in samples; 0 = none) before resampling:
    /// removes the centimetre jitter of a recorded ground truth that double differentiation
    /// would turn into m/s^2 of acceleration noise.
    pub smoothing_sigma_samples: f64,
    /// Height of the body origin (IMU) above the ground plane, metres.
    pub height_m: f64,
    /// Roll and pitch sway amplitude, radians (roll `A sin(0.9 t)`, pitch `A/2 sin(0.6 t + 1)`).
    pub attitude_amplitude_rad: f64,
}

impl Default for PathMotionOptions {
    fn default() -> Self {
        Self { smoothing_sigma_samples: 2.0, height_m: 1.9, attitude_amplitude_rad: 0.3f64.to_radians() }
    }
}

/// The replayed motion. Time `start_time_s` (GPS seconds) is the path's zero.
#[derive(Debug, Clone)]
pub struct PathMotion {
    pub start_time_s: f64,
    /// Path time of control point 0, seconds.
    first_control_s: f64,
    control_xy_m: Vec<DVec2>,
    control_yaw_rad: Vec<f64>,
    pub options: PathMotionOptions,
}

/// Gaussian smoothing by index; beyond the ends the samples are mirrored through the end point
/// (`2 v_0 - v_j`), which keeps a straight constant-speed run straight up to the ends.
fn gaussian_smooth<T>(values: &[T], sigma: f64) -> Vec<T>
where
    T: Copy + std::ops::Mul<f64, Output = T> + std::ops::Add<Output = T>,
{
    if sigma <= 0.0 || values.len() < 2 {
        return values.to_vec();
    }
    let n = values.len() as isize;
    let at = |j: isize| -> T {
        if j < 0 {
            values[0] * 2.0 + values[(-j).min(n - 1) as usize] * -1.0
        } else if j >= n {
            values[(n - 1) as usize] * 2.0 + values[(2 * (n - 1) - j).max(0) as usize] * -1.0
        } else {
            values[j as usize]
        }
    };
    let r = (3.0 * sigma).ceil() as isize;
    (0..n)
        .map(|i| {
            let (mut acc, mut wsum) = (values[0] * 0.0, 0.0);
            for j in i - r..=i + r {
                let w = (-0.5 * ((j - i) as f64 / sigma).powi(2)).exp();
                acc = acc + at(j) * w;
                wsum += w;
            }
            acc * (1.0 / wsum)
        })
        .collect()
}

/// Linear interpolation of `values` sampled at `times` (increasing) at `t` (clamped).
fn lerp_at<T>(times: &[f64], values: &[T], t: f64) -> T
where
    T: Copy + std::ops::Mul<f64, Output = T> + std::ops::Add<Output = T>,
{
    let k = times.partition_point(|&x| x <= t).clamp(1, times.len() - 1);
    let f = ((t - times[k - 1]) / (times[k] - times[k - 1])).clamp(0.0, 1.0);
    values[k - 1] * (1.0 - f) + values[k] * f
}

/// Pad by constant-velocity extrapolation at both ends.
fn pad<T>(values: Vec<T>) -> Vec<T>
where
    T: Copy + std::ops::Mul<f64, Output = T> + std::ops::Add<Output = T>,
{
    let n = values.len();
    let (first, second, last, before) = (values[0], values[1], values[n - 1], values[n - 2]);
    let mut out: Vec<T> = (1..=PAD).rev().map(|k| first + (first * -1.0 + second) * -(k as f64)).collect();
    out.extend(values);
    out.extend((1..=PAD).map(|k| last + (before * -1.0 + last) * k as f64));
    out
}

/// Uniform cubic B-spline basis and its derivative at fraction `f`.
fn basis(f: f64) -> ([f64; 4], [f64; 4]) {
    let (f2, f3, g) = (f * f, f * f * f, 1.0 - f);
    (
        [g * g * g / 6.0, (3.0 * f3 - 6.0 * f2 + 4.0) / 6.0, (-3.0 * f3 + 3.0 * f2 + 3.0 * f + 1.0) / 6.0, f3 / 6.0],
        [-g * g / 2.0, (3.0 * f2 - 4.0 * f) / 2.0, (-3.0 * f2 + 2.0 * f + 1.0) / 2.0, f2 / 2.0],
    )
}

impl PathMotion {
    /// Smooth, resample at 10 Hz and pad `samples` (at least 2); path time 0 is GPS `start_time_s`.
    pub fn new(samples: &PathSamples, start_time_s: f64, options: PathMotionOptions) -> Self {
        let xy = gaussian_smooth(&samples.xy_m, options.smoothing_sigma_samples);
        let yaw = gaussian_smooth(&samples.yaw_rad, options.smoothing_sigma_samples);
        let (t_a, t_b) = (samples.times_s[0], samples.times_s[samples.times_s.len() - 1]);
        let n = (((t_b - t_a) / CONTROL_DT_S).floor() as usize + 1).max(2);
        let grid: Vec<f64> = (0..n).map(|k| t_a + k as f64 * CONTROL_DT_S).collect();
        let control_xy_m = pad(grid.iter().map(|&t| lerp_at(&samples.times_s, &xy, t)).collect());
        let control_yaw_rad = pad(grid.iter().map(|&t| lerp_at(&samples.times_s, &yaw, t)).collect());
        Self { start_time_s, first_control_s: t_a - PAD as f64 * CONTROL_DT_S, control_xy_m, control_yaw_rad, options }
    }

    /// Index, fraction in control space at GPS `time_s` (clamped to the padded range).
    fn locate(&self, time_s: f64) -> (usize, f64) {
        let u = (time_s - self.start_time_s - self.first_control_s) / CONTROL_DT_S;
        let max = (self.control_xy_m.len() - 3) as f64;
        let u = u.clamp(1.0, max - 1e-9);
        (u.floor() as usize, u.fract())
    }

    fn spline<T>(values: &[T], i: usize, w: [f64; 4]) -> T
    where
        T: Copy + std::ops::Mul<f64, Output = T> + std::ops::Add<Output = T>,
    {
        values[i - 1] * w[0] + values[i] * w[1] + values[i + 1] * w[2] + values[i + 2] * w[3]
    }

    /// Ground position (x, y) at GPS `time_s`, metres.
    pub fn ground_xy_m(&self, time_s: f64) -> DVec2 {
        let (i, f) = self.locate(time_s);
        Self::spline(&self.control_xy_m, i, basis(f).0)
    }

    /// ENU yaw of body x at GPS `time_s`, radians (unwrapped).
    pub fn yaw_rad(&self, time_s: f64) -> f64 {
        let (i, f) = self.locate(time_s);
        Self::spline(&self.control_yaw_rad, i, basis(f).0)
    }

    /// Roll, pitch (Applanix, radians) at GPS `time_s`.
    fn roll_pitch_rad(&self, time_s: f64) -> (f64, f64) {
        let t = time_s - self.start_time_s;
        let a = self.options.attitude_amplitude_rad;
        (a * (t * 0.9).sin(), 0.5 * a * (t * 0.6 + 1.0).sin())
    }
}

impl BodyMotion for PathMotion {
    fn world_from_body(&self, time_s: f64) -> Pose {
        let (roll, pitch) = self.roll_pitch_rad(time_s);
        // ENU yaw (from east, counter-clockwise) to NED heading (from north, clockwise).
        let heading = std::f64::consts::FRAC_PI_2 - self.yaw_rad(time_s);
        let ned_from_body = quat_from_roll_pitch_heading_rad(roll, pitch, heading);
        let enu_from_ned = DQuat::from_mat3(&enu_from_ned());
        Pose::new(enu_from_ned * ned_from_body, self.ground_xy_m(time_s).extend(self.options.height_m))
    }

    fn velocity_mps(&self, time_s: f64) -> DVec3 {
        let (i, f) = self.locate(time_s);
        (Self::spline(&self.control_xy_m, i, basis(f).1) / CONTROL_DT_S).extend(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn velocity_is_derivative_and_spline_reproduces_a_line() {
        let times_s: Vec<f64> = (0..50).map(|k| k as f64 * 0.1037).collect();
        let xy_m: Vec<DVec2> = times_s.iter().map(|&t| DVec2::new(8.0 * t, 0.3 * t * t)).collect();
        let samples = PathSamples {
            yaw_rad: vec![0.0; times_s.len()],
            times_s,
            xy_m,
            source: "test".into(),
            first_source_index: 0,
            end_time_s: 5.0,
        };
        let m =
            PathMotion::new(&samples, 100.0, PathMotionOptions { smoothing_sigma_samples: 0.0, ..Default::default() });
        let h = 1e-5;
        for t in [100.0, 101.33, 104.0] {
            let numeric = (m.world_from_body(t + h).translation - m.world_from_body(t - h).translation) / (2.0 * h);
            assert!((numeric - m.velocity_mps(t)).length() < 1e-6, "{t}");
            let truth = DVec2::new(8.0 * (t - 100.0), 0.3 * (t - 100.0).powi(2));
            // A cubic B-spline through a quadratic is off by P''/6 * dt^2 = 0.6/6 * 0.01 m.
            assert!((m.ground_xy_m(t) - truth).length() < 2e-3, "{t}: {} vs {truth}", m.ground_xy_m(t));
        }
    }
}
