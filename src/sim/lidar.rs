//! Spinning multi-beam LiDARs (VLP-16, HDL-32E, HDL-64E layouts) ray cast at each firing time while the
//! platform moves, so scans carry motion distortion as real ones do.

use glam::{DQuat, DVec3};
use rayon::prelude::*;
use serde::Serialize;

use super::interfaces::{BodyMotion, RayCast};
use super::lanes_intensity::RangeFalloff;
use super::noise::gaussian;
use super::primitives::Ray;
use crate::geometry::{Mounting, Pose};

/// Beam layout and timing of a spinning LiDAR. Sensor frame: x forward, y left, z up (Velodyne).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LidarModel {
    pub name: String,
    /// Beam elevations, radians.
    pub elevations_rad: Vec<f64>,
    /// Revolutions per second.
    pub rotation_hz: f64,
    /// Firings (azimuth steps) per revolution; all beams fire together at each step.
    pub firings_per_revolution: usize,
    pub min_range_m: f64,
    pub max_range_m: f64,
}

impl LidarModel {
    /// Velodyne VLP-16: 16 beams -15..+15 deg every 2 deg, 10 Hz, 0.2 deg azimuth steps.
    pub fn vlp16() -> Self {
        Self {
            name: "VLP-16".into(),
            elevations_rad: (0..16).map(|i| (-15.0 + 2.0 * i as f64).to_radians()).collect(),
            rotation_hz: 10.0,
            firings_per_revolution: 1800,
            min_range_m: 0.5,
            max_range_m: 100.0,
        }
    }

    /// Velodyne HDL-32E: 32 beams -30.67..+10.67 deg (4/3 deg steps), 10 Hz, ~0.17 deg steps.
    pub fn hdl32e() -> Self {
        Self {
            name: "HDL-32E".into(),
            elevations_rad: (0..32).map(|i| (-30.67 + 4.0 / 3.0 * i as f64).to_radians()).collect(),
            rotation_hz: 10.0,
            firings_per_revolution: 2170,
            min_range_m: 1.0,
            max_range_m: 80.0,
        }
    }

    /// Velodyne HDL-64E-like (KITTI's sensor): 64 beams, an upper block of 32 from +2 deg down in
    /// 1/3 deg steps (to -8.33) and a lower block of 32 from -8.83 to -24.8 deg (~0.515 deg steps),
    /// 10 Hz, 2000 azimuth steps (0.18 deg; KITTI scans hold ~1900 points per ring), 1..120 m.
    pub fn hdl64e() -> Self {
        let upper = (0..32).map(|i| 2.0 - f64::from(i) / 3.0);
        let lower = (0..32).map(|i| -8.83 - (24.8 - 8.83) * f64::from(i) / 31.0);
        Self {
            name: "HDL-64E".into(),
            elevations_rad: upper.chain(lower).map(f64::to_radians).collect(),
            rotation_hz: 10.0,
            firings_per_revolution: 2000,
            min_range_m: 1.0,
            max_range_m: 120.0,
        }
    }

    /// Nominal `body_from_lidar` rotation for a level, forward-facing head: body (x fwd, y right,
    /// z down) from Velodyne (x fwd, y left, z up) is a half turn about x.
    pub fn base_rotation() -> DQuat {
        DQuat::from_rotation_x(std::f64::consts::PI)
    }
}

/// One simulated return with its exact ground truth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LidarReturn {
    /// Firing time (GPS seconds of week).
    pub time_s: f64,
    /// Point in the sensor frame at its firing time (what the LiDAR reports; noise included).
    pub point_in_lidar_m: DVec3,
    /// Noise-free surface point, world frame.
    pub true_point_in_world_m: DVec3,
    /// Intensity 0..65535 from reflectivity and incidence angle.
    pub intensity: u16,
    /// True surface colour at the point.
    pub true_rgb: [u8; 3],
    /// 0 = ground, else the scene object id.
    pub object_id: u32,
    pub beam: u16,
}

/// Noise switches for LiDAR simulation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LidarNoise {
    /// 1-sigma range noise, metres (0 = off).
    pub range_sigma_m: f64,
    pub seed: u64,
    /// How intensity is made.
    pub intensity: IntensityModel,
}

/// How a return's intensity is made.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub enum IntensityModel {
    /// `65535 * reflectivity * (0.3 + 0.7 cos(incidence))`, no range falloff, no noise.
    #[default]
    Lambertian,
    /// Range and incidence falloff with noise (lanes scenario).
    RangeFalloff(RangeFalloff),
}

/// Simulate revolution `revolution` (0-based from `start_time_s`). Firings are cast in parallel;
/// each sample's noise depends only on (seed, firing, beam), so output is thread-count independent.
pub fn simulate_revolution(
    scene: &(impl RayCast + ?Sized),
    motion: &(impl BodyMotion + ?Sized),
    mounting: &Mounting,
    model: &LidarModel,
    start_time_s: f64,
    revolution: u64,
    noise: &LidarNoise,
) -> Vec<LidarReturn> {
    let body_from_lidar = mounting.body_from_sensor();
    let n = model.firings_per_revolution;
    let period_s = 1.0 / model.rotation_hz;
    let per_firing: Vec<Vec<LidarReturn>> = (0..n)
        .into_par_iter()
        .map(|k| {
            let firing = revolution * n as u64 + k as u64;
            let time_s = start_time_s + revolution as f64 * period_s + k as f64 * period_s / n as f64;
            // Azimuth turns clockwise seen from above (as Velodyne), starting backwards.
            let azimuth = std::f64::consts::PI - 2.0 * std::f64::consts::PI * k as f64 / n as f64;
            let world_from_lidar: Pose = motion.world_from_body(time_s) * body_from_lidar;
            let mut out = Vec::with_capacity(model.elevations_rad.len());
            for (beam, &elev) in model.elevations_rad.iter().enumerate() {
                let dir_lidar = DVec3::new(elev.cos() * azimuth.cos(), elev.cos() * azimuth.sin(), elev.sin());
                let ray = Ray {
                    origin: world_from_lidar.translation,
                    direction: world_from_lidar.transform_vector(dir_lidar),
                };
                let Some(hit) = scene.cast(&ray, model.min_range_m, model.max_range_m) else {
                    continue;
                };
                let noise_m = if noise.range_sigma_m > 0.0 {
                    noise.range_sigma_m * gaussian(noise.seed, firing, beam as u64)
                } else {
                    0.0
                };
                let range_m = hit.t_m + noise_m;
                let cos_incidence = (-ray.direction.dot(hit.normal)).clamp(0.0, 1.0);
                let reflectivity = f64::from(hit.material.reflectivity);
                let intensity = match noise.intensity {
                    IntensityModel::Lambertian => (65535.0 * reflectivity * (0.3 + 0.7 * cos_incidence)).round(),
                    IntensityModel::RangeFalloff(model) => f64::from(model.intensity(
                        reflectivity,
                        cos_incidence,
                        range_m,
                        noise.seed,
                        firing,
                        beam as u64,
                    )),
                };
                out.push(LidarReturn {
                    time_s,
                    point_in_lidar_m: dir_lidar * range_m,
                    true_point_in_world_m: hit.point,
                    intensity: intensity.clamp(0.0, 65535.0) as u16,
                    true_rgb: hit.color(),
                    object_id: hit.object_id,
                    beam: beam as u16,
                });
            }
            out
        })
        .collect();
    per_firing.into_iter().flatten().collect()
}
