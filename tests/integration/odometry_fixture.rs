//! Short simulated KITTI-style sequences for the odometry tests: the corridor scene driven with a
//! chosen weave, VLP-16 sweeps with per-point times, an IMU log and exact truth.

use std::path::Path;

use georay::geometry::Pose;
use georay::io::{write_kitti_bin, ExtraField, ExtraValues, PointChunk, REFLECTANCE};
use georay::sim::imu::{imu_csv, simulate_imu, ImuNoise};
use georay::sim::lidar::{simulate_revolution, IntensityModel, LidarNoise};
use georay::sim::{build_world, SimConfig};
use georay::trajectory::{kitti::write_kitti, Trajectory};

/// How to drive.
#[derive(Debug, Clone, Copy)]
pub struct Drive {
    pub scans: usize,
    pub speed_mps: f64,
    pub weave_amplitude_m: f64,
    pub weave_period_s: f64,
    pub imu_noise: bool,
}

impl Default for Drive {
    fn default() -> Self {
        Self { scans: 30, speed_mps: 10.0, weave_amplitude_m: 0.4, weave_period_s: 12.0, imu_noise: true }
    }
}

/// Write the sequence into `dir`; returns the true `lidar0_from_lidar` at each sweep start.
pub fn write_sequence(dir: &Path, drive: &Drive) -> Vec<Pose> {
    let cfg = SimConfig { length_m: drive.speed_mps * drive.scans as f64 * 0.1 + 60.0, ..SimConfig::default() };
    let mut world = build_world(&cfg);
    world.motion.speed_mps = drive.speed_mps;
    world.motion.weave_amplitude_m = drive.weave_amplitude_m;
    world.motion.weave_period_s = drive.weave_period_s;
    let lidar = &world.lidars[0];
    let period_s = 1.0 / lidar.model.rotation_hz;
    let noise = LidarNoise { range_sigma_m: 0.01, seed: 5, intensity: IntensityModel::Lambertian };
    let body_from_lidar = lidar.mounting.body_from_sensor();
    std::fs::create_dir_all(dir.join("velodyne")).unwrap();
    let mut poses = Vec::new();
    let mut times = String::new();
    for k in 0..drive.scans {
        let start = world.start_s + k as f64 * period_s;
        let returns = simulate_revolution(
            &world.scene,
            &world.motion,
            &lidar.mounting,
            &lidar.model,
            world.start_s,
            k as u64,
            &noise,
        );
        let chunk = PointChunk {
            positions_m: returns.iter().map(|r| r.point_in_lidar_m).collect(),
            extra: vec![ExtraField::new(
                REFLECTANCE,
                ExtraValues::F32(returns.iter().map(|r| f32::from(r.intensity) / 65535.0).collect()),
            )],
            ..PointChunk::default()
        };
        write_kitti_bin(&dir.join("velodyne").join(format!("{k:06}.bin")), &chunk).unwrap();
        let t: Vec<u8> = returns.iter().flat_map(|r| ((r.time_s - start) as f32).to_le_bytes()).collect();
        std::fs::write(dir.join("velodyne").join(format!("{k:06}.time")), t).unwrap();
        poses.push(world.motion.world_from_body(start) * body_from_lidar);
        times += &format!("{:.6}\n", k as f64 * period_s);
    }
    let first_inv = poses[0].inverse();
    let relative: Vec<Pose> = poses.iter().map(|p| first_inv * *p).collect();
    let stamps: Vec<f64> = (0..drive.scans).map(|k| k as f64 * period_s).collect();
    write_kitti(&dir.join("poses.txt"), &Trajectory::new(stamps, relative.clone()).unwrap()).unwrap();
    std::fs::write(dir.join("times.txt"), times).unwrap();
    let imu_noise = if drive.imu_noise { ImuNoise::mems() } else { ImuNoise::off() };
    let end = world.start_s + (drive.scans as f64 + 1.0) * period_s;
    let imu = simulate_imu(&world.motion, world.start_s - 0.2, end, 200.0, &imu_noise);
    std::fs::write(dir.join("imu.csv"), imu_csv(&imu)).unwrap();
    let q = body_from_lidar.rotation;
    let t = body_from_lidar.translation;
    let json = serde_json::json!({
        "time_origin_s": world.start_s,
        "body_from_lidar": {"translation_m": [t.x, t.y, t.z], "rotation_xyzw": [q.x, q.y, q.z, q.w]},
        "imu_noise": imu_noise,
    });
    std::fs::write(dir.join("sequence.json"), serde_json::to_string_pretty(&json).unwrap()).unwrap();
    relative
}

/// Errors of an estimate against the truth: the end point's distance as a percentage of the path
/// length, and the largest per-scan step error (metres).
pub fn drift(truth: &[Pose], estimate: &[Pose]) -> (f64, f64) {
    let (end_pct, worst_step_m, _) = errors(truth, estimate);
    (end_pct, worst_step_m)
}

/// [`drift`] and the RMS position error over all scans (metres, no alignment: both start at the
/// same pose).
pub fn errors(truth: &[Pose], estimate: &[Pose]) -> (f64, f64, f64) {
    assert_eq!(truth.len(), estimate.len());
    let path_m: f64 = truth.windows(2).map(|w| (w[1].translation - w[0].translation).length()).sum();
    let end = (truth[truth.len() - 1].translation - estimate[estimate.len() - 1].translation).length();
    let worst_step = (1..truth.len())
        .map(|k| {
            let t = truth[k - 1].inverse() * truth[k];
            let e = estimate[k - 1].inverse() * estimate[k];
            (t.translation - e.translation).length()
        })
        .fold(0.0, f64::max);
    let rms = (truth.iter().zip(estimate).map(|(t, e)| (t.translation - e.translation).length_squared()).sum::<f64>()
        / truth.len() as f64)
        .sqrt();
    (100.0 * end / path_m, worst_step, rms)
}
