//! IMU samples (gyro + accelerometer in the body frame) from the true motion, with optional white
//! noise and bias random walk.

use glam::DVec3;
use serde::Serialize;

use super::interfaces::BodyMotion;
use super::noise::gaussian;

/// Standard gravity, m/s^2 (ENU world: gravity is -z).
pub const GRAVITY_MPS2: f64 = 9.80665;

/// IMU noise switches (all zero = perfect IMU).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ImuNoise {
    /// Gyro white noise density, rad/s/sqrt(Hz).
    pub gyro_noise_radps_per_sqrt_hz: f64,
    /// Accelerometer white noise density, m/s^2/sqrt(Hz).
    pub accel_noise_mps2_per_sqrt_hz: f64,
    /// Gyro bias random walk, rad/s/sqrt(s).
    pub gyro_bias_walk_radps_per_sqrt_s: f64,
    /// Accelerometer bias random walk, m/s^2/sqrt(s).
    pub accel_bias_walk_mps2_per_sqrt_s: f64,
    pub seed: u64,
}

impl ImuNoise {
    /// A tactical-grade MEMS IMU.
    pub fn mems() -> Self {
        Self {
            gyro_noise_radps_per_sqrt_hz: 1.7e-4,
            accel_noise_mps2_per_sqrt_hz: 2.0e-3,
            gyro_bias_walk_radps_per_sqrt_s: 2.0e-5,
            accel_bias_walk_mps2_per_sqrt_s: 3.0e-4,
            seed: 3,
        }
    }

    /// No noise.
    pub fn off() -> Self {
        Self {
            gyro_noise_radps_per_sqrt_hz: 0.0,
            accel_noise_mps2_per_sqrt_hz: 0.0,
            gyro_bias_walk_radps_per_sqrt_s: 0.0,
            accel_bias_walk_mps2_per_sqrt_s: 0.0,
            seed: 0,
        }
    }
}

/// One IMU sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImuSample {
    pub time_s: f64,
    /// Angular rate of body w.r.t. world, in body axes, rad/s.
    pub gyro_radps: DVec3,
    /// Specific force in body axes, m/s^2 (reads +9.8 up-ish at rest: body z is down, so about -g on z).
    pub accel_mps2: DVec3,
}

/// True IMU biases at one sample (what `simulate_imu_with_biases` added before the white noise).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImuBias {
    pub time_s: f64,
    pub gyro_radps: DVec3,
    pub accel_mps2: DVec3,
}

/// Sample the IMU at `rate_hz` over [start_s, end_s].
pub fn simulate_imu(
    motion: &(impl BodyMotion + ?Sized),
    start_s: f64,
    end_s: f64,
    rate_hz: f64,
    noise: &ImuNoise,
) -> Vec<ImuSample> {
    simulate_imu_with_biases(motion, start_s, end_s, rate_hz, noise).0
}

/// Sample the IMU at `rate_hz` over [start_s, end_s], with the true bias of each sample:
/// `measured = true + bias_k + white_k`, then `bias_{k+1} = bias_k + walk_k`.
pub fn simulate_imu_with_biases(
    motion: &(impl BodyMotion + ?Sized),
    start_s: f64,
    end_s: f64,
    rate_hz: f64,
    noise: &ImuNoise,
) -> (Vec<ImuSample>, Vec<ImuBias>) {
    let n = ((end_s - start_s) * rate_hz).floor() as usize + 1;
    let dt = 1.0 / rate_hz;
    let h = 1e-4;
    let mut gyro_bias = DVec3::ZERO;
    let mut accel_bias = DVec3::ZERO;
    let g = |stream: u64, k: usize| {
        DVec3::new(
            gaussian(noise.seed, stream, 3 * k as u64),
            gaussian(noise.seed, stream, 3 * k as u64 + 1),
            gaussian(noise.seed, stream, 3 * k as u64 + 2),
        )
    };
    (0..n)
        .map(|k| {
            let t = start_s + k as f64 * dt;
            let q = motion.world_from_body(t).rotation;
            // omega_body = 2 * vec(q^-1 * dq/dt), central difference.
            let dq = (motion.world_from_body(t + h).rotation - motion.world_from_body(t - h).rotation) * (0.5 / h);
            let omega = (q.inverse() * dq) * 2.0;
            let gyro_true = DVec3::new(omega.x, omega.y, omega.z);
            let accel_world = (motion.velocity_mps(t + h) - motion.velocity_mps(t - h)) / (2.0 * h);
            // Specific force f = a - g_vec, g_vec = (0, 0, -g) in ENU.
            let f_world = accel_world + DVec3::new(0.0, 0.0, GRAVITY_MPS2);
            let accel_true = q.inverse() * f_world;
            let white_gyro = g(1, k) * noise.gyro_noise_radps_per_sqrt_hz * rate_hz.sqrt();
            let white_accel = g(2, k) * noise.accel_noise_mps2_per_sqrt_hz * rate_hz.sqrt();
            let sample = ImuSample {
                time_s: t,
                gyro_radps: gyro_true + gyro_bias + white_gyro,
                accel_mps2: accel_true + accel_bias + white_accel,
            };
            let bias = ImuBias { time_s: t, gyro_radps: gyro_bias, accel_mps2: accel_bias };
            gyro_bias += g(3, k) * noise.gyro_bias_walk_radps_per_sqrt_s * dt.sqrt();
            accel_bias += g(4, k) * noise.accel_bias_walk_mps2_per_sqrt_s * dt.sqrt();
            (sample, bias)
        })
        .unzip()
}

/// CSV text: `time_s,gyro_x_radps,gyro_y_radps,gyro_z_radps,accel_x_mps2,accel_y_mps2,accel_z_mps2`.
pub fn imu_csv(samples: &[ImuSample]) -> String {
    let mut s = String::from("time_s,gyro_x_radps,gyro_y_radps,gyro_z_radps,accel_x_mps2,accel_y_mps2,accel_z_mps2\n");
    for x in samples {
        let (w, a) = (x.gyro_radps, x.accel_mps2);
        s.push_str(&format!("{:.6},{:.9},{:.9},{:.9},{:.9},{:.9},{:.9}\n", x.time_s, w.x, w.y, w.z, a.x, a.y, a.z));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::super::platform::Motion;
    use super::*;

    #[test]
    fn level_platform_at_rest_reads_gravity_on_body_z() {
        let mut m = Motion::mms_car(0.0, 0.0);
        m.speed_mps = 0.0;
        m.speed_variation_mps = 0.0;
        m.weave_amplitude_m = 0.0;
        m.attitude_amplitude_rad = 0.0;
        let s = simulate_imu(&m, 0.0, 1.0, 100.0, &ImuNoise::off());
        for x in &s {
            assert!((x.accel_mps2 - DVec3::new(0.0, 0.0, -GRAVITY_MPS2)).length() < 1e-6, "{:?}", x.accel_mps2);
            assert!(x.gyro_radps.length() < 1e-9);
        }
    }
}
