//! `georay sim --scene sequence`: write a KITTI-style LiDAR + IMU sequence with exact truth.
//!
//! Layout of OUT (all times GPS seconds of week = `time_origin_s` + times.txt):
//! - `velodyne/NNNNNN.bin`: float32 x y z reflectance (0..1) per point, LiDAR frame (x forward,
//!   y left, z up) at each point's own firing time (motion distortion kept).
//! - `velodyne/NNNNNN.time`: raw little-endian f32 per point, same order: seconds since that scan's
//!   times.txt stamp, which is the sweep start; 0 <= t < 1 / rotation_hz.
//! - `times.txt`: sweep starts, seconds from the first; `poses.txt`: true lidar0_from_lidar at each
//!   sweep start (KITTI 3x4 rows); `calib.txt`: KITTI odometry calib with Tr = identity.
//! - `imu.csv`: body-frame gyro and accelerometer (georay's imu_csv format), absolute times.
//! - `truth/imu_biases.csv`, `truth/trajectory_true.tum` (world_from_body at the IMU rate),
//!   `truth/objects.json`; `sequence.json` (see [`SequenceMeta`]); `project.toml`.

use std::io::Write;
use std::path::{Path, PathBuf};

use glam::DMat4;
use serde::Serialize;

use super::imu::{imu_csv, simulate_imu_with_biases, ImuBias, ImuNoise, GRAVITY_MPS2};
use super::interfaces::BodyMotion;
use super::lidar::{simulate_revolution, IntensityModel, LidarModel, LidarNoise};
use super::outputs::{kitti_chunk, write_json, write_kitti_odometry_calib};
use super::path_layout::DegradeKind;
use super::sequence_world::{build_sequence_world, SequenceConfig, SequenceWorld};
use crate::geometry::Pose;
use crate::io::{write_atomically, write_bytes_atomically, write_kitti_bin};
use crate::project::{Dataset, LidarSpec, MountingSpec, Project, TrajectorySpec};
use crate::trajectory::{kitti::write_kitti, kitti::write_times, tum::write_tum, Trajectory, TrajectoryFormat};
use crate::{Error, Result};

/// A degraded stretch as written to sequence.json.
#[derive(Debug, Clone, Serialize)]
pub struct DegradedInterval {
    pub kind: DegradeKind,
    /// Stations along the drive, metres from its start.
    pub station_m: [f64; 2],
    /// Times on the times.txt base, seconds.
    pub time_s: [f64; 2],
    /// First and last scan whose sweep starts inside the stretch (inclusive), if any.
    pub scans: Option<[u64; 2]>,
}

/// The LiDAR as written to sequence.json.
#[derive(Debug, Clone, Serialize)]
pub struct LidarMeta {
    pub name: String,
    pub model: LidarModel,
    pub rotation_hz: f64,
    pub beams: usize,
    /// How a sweep turns and which way its first firing points.
    pub sweep: &'static str,
    pub range_sigma_m: f64,
}

/// The IMU as written to sequence.json.
#[derive(Debug, Clone, Serialize)]
pub struct ImuMeta {
    pub file: &'static str,
    pub rate_hz: f64,
    pub frame: &'static str,
    pub noise: ImuNoise,
    pub biases_file: &'static str,
    pub bias_model: &'static str,
    pub gravity_mps2: f64,
}

/// `sequence.json`: what a reader needs to use the sequence.
#[derive(Debug, Clone, Serialize)]
pub struct SequenceMeta {
    pub format: &'static str,
    /// GPS seconds of week of times.txt's zero (the first sweep start).
    pub time_origin_s: f64,
    pub time_system: &'static str,
    /// "sweep_start": a scan's times.txt stamp and poses.txt pose are at its first firing.
    pub scan_stamp: &'static str,
    pub point_time_file: &'static str,
    pub scans: u64,
    pub lidar: LidarMeta,
    pub frames: [&'static str; 3],
    /// `body_from_lidar`, 4x4 row-major.
    pub body_from_lidar: [[f64; 4]; 4],
    /// `world_from_lidar` at scan 0, 4x4 row-major (poses.txt times this = world poses).
    pub world_from_lidar0: [[f64; 4]; 4],
    pub imu: ImuMeta,
    pub degraded: Vec<DegradedInterval>,
    pub path_source: String,
    pub path: &'static str,
    pub config: SequenceConfig,
}

/// What a sequence run wrote.
#[derive(Debug, Clone, Serialize)]
pub struct SequenceSummary {
    pub out_dir: PathBuf,
    pub scans: u64,
    pub points: u64,
    pub imu_samples: u64,
    pub duration_s: f64,
    pub scene_objects: usize,
    pub project: PathBuf,
}

fn rows(m: DMat4) -> [[f64; 4]; 4] {
    let t = m.transpose();
    [t.x_axis.to_array(), t.y_axis.to_array(), t.z_axis.to_array(), t.w_axis.to_array()]
}

fn write_text(path: &Path, text: &str) -> Result<()> {
    write_atomically(path, |f| f.write_all(text.as_bytes()).map_err(|e| Error::io(path, e)))
}

/// Bias CSV text: `time_s,gyro_bias_{x,y,z}_radps,accel_bias_{x,y,z}_mps2`, body frame.
pub fn imu_biases_csv(biases: &[ImuBias]) -> String {
    let mut s = String::from(
        "time_s,gyro_bias_x_radps,gyro_bias_y_radps,gyro_bias_z_radps,accel_bias_x_mps2,accel_bias_y_mps2,accel_bias_z_mps2\n",
    );
    for b in biases {
        let (w, a) = (b.gyro_radps, b.accel_mps2);
        s.push_str(&format!(
            "{:.6},{:.12},{:.12},{:.12},{:.12},{:.12},{:.12}\n",
            b.time_s, w.x, w.y, w.z, a.x, a.y, a.z
        ));
    }
    s
}

/// Build the world of `cfg` and write the sequence under `out_dir`; `progress(done, total)` per scan.
pub fn write_sequence(
    cfg: &SequenceConfig,
    out_dir: &Path,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<SequenceSummary> {
    let world = build_sequence_world(cfg)?;
    for sub in ["velodyne", "truth"] {
        std::fs::create_dir_all(out_dir.join(sub)).map_err(|e| Error::io(out_dir.join(sub), e))?;
    }
    let model = &world.lidar.model;
    let period_s = 1.0 / model.rotation_hz;
    let all_scans = ((world.end_s - world.start_s) / period_s).floor() as u64;
    let scans = cfg.max_scans.map_or(all_scans, |m| m.min(all_scans));
    if scans == 0 {
        return Err(Error::InvalidInput("the drive is shorter than one LiDAR sweep".into()));
    }
    let body_from_lidar = world.lidar.mounting.body_from_sensor();
    let noise =
        LidarNoise { range_sigma_m: cfg.lidar_range_sigma_m, seed: cfg.seed, intensity: IntensityModel::Lambertian };
    let (mut times, mut poses, mut points) = (Vec::new(), Vec::new(), 0u64);
    for scan in 0..scans {
        let sweep_start_s = world.start_s + scan as f64 * period_s;
        let returns =
            simulate_revolution(&world.scene, &world.motion, &world.lidar.mounting, model, world.start_s, scan, &noise);
        let stem = out_dir.join("velodyne").join(format!("{scan:06}"));
        write_kitti_bin(&stem.with_extension("bin"), &kitti_chunk(&returns))?;
        let bytes: Vec<u8> = returns.iter().flat_map(|r| ((r.time_s - sweep_start_s) as f32).to_le_bytes()).collect();
        write_bytes_atomically(&stem.with_extension("time"), &bytes)?;
        times.push(sweep_start_s);
        poses.push(world.motion.world_from_body(sweep_start_s) * body_from_lidar);
        points += returns.len() as u64;
        progress(scan + 1, scans);
    }
    let world_from_lidar0 = poses[0];
    let relative: Vec<Pose> = poses.iter().map(|p| world_from_lidar0.inverse() * *p).collect();
    write_kitti(&out_dir.join("poses.txt"), &Trajectory::new(times.clone(), relative)?)?;
    let rel_times: Vec<f64> = times.iter().map(|t| t - world.start_s).collect();
    write_times(&out_dir.join("times.txt"), &rel_times)?;
    write_kitti_odometry_calib(&out_dir.join("calib.txt"))?;
    // IMU over the written sweeps (plus the last sweep's end).
    let imu_end_s = world.start_s + scans as f64 * period_s;
    let imu_noise = if cfg.imu_noise { ImuNoise { seed: cfg.seed, ..ImuNoise::mems() } } else { ImuNoise::off() };
    let (imu, biases) = simulate_imu_with_biases(&world.motion, world.start_s, imu_end_s, cfg.imu_rate_hz, &imu_noise);
    write_text(&out_dir.join("imu.csv"), &imu_csv(&imu))?;
    write_text(&out_dir.join("truth/imu_biases.csv"), &imu_biases_csv(&biases))?;
    let truth_times: Vec<f64> = imu.iter().map(|s| s.time_s).collect();
    let truth_poses: Vec<Pose> = truth_times.iter().map(|&t| world.motion.world_from_body(t)).collect();
    let truth_path = out_dir.join("truth/trajectory_true.tum");
    write_tum(&truth_path, &Trajectory::new(truth_times, truth_poses)?)?;
    write_json(&out_dir.join("truth/objects.json"), &world.scene.objects)?;
    let meta = sequence_meta(cfg, &world, scans, imu_noise, body_from_lidar, world_from_lidar0);
    write_json(&out_dir.join("sequence.json"), &meta)?;
    let project = write_sequence_project(&world, out_dir, &truth_path)?;
    Ok(SequenceSummary {
        out_dir: out_dir.to_path_buf(),
        scans,
        points,
        imu_samples: imu.len() as u64,
        duration_s: scans as f64 * period_s,
        scene_objects: world.scene.objects.len(),
        project,
    })
}

fn sequence_meta(
    cfg: &SequenceConfig,
    world: &SequenceWorld,
    scans: u64,
    imu_noise: ImuNoise,
    body_from_lidar: Pose,
    world_from_lidar0: Pose,
) -> SequenceMeta {
    let model = &world.lidar.model;
    let period_s = 1.0 / model.rotation_hz;
    let degraded = world
        .degraded
        .iter()
        .map(|d| {
            let time_s = d.station_m.map(|s| world.time_at_station(s) - world.start_s);
            let first = (time_s[0] / period_s).ceil() as u64;
            let last = ((time_s[1] / period_s).floor() as u64).min(scans.saturating_sub(1));
            DegradedInterval {
                kind: d.kind,
                station_m: d.station_m,
                time_s,
                scans: (first <= last).then_some([first, last]),
            }
        })
        .collect();
    SequenceMeta {
        format: "georay-sim-sequence/1",
        time_origin_s: world.start_s,
        time_system: "GPS seconds of week",
        scan_stamp: "sweep_start",
        point_time_file: "velodyne/NNNNNN.time: little-endian f32 per point in .bin order, seconds since the scan's times.txt stamp (its sweep start), 0 <= t < 1/rotation_hz",
        scans,
        lidar: LidarMeta {
            name: model.name.clone(),
            model: model.clone(),
            rotation_hz: model.rotation_hz,
            beams: model.elevations_rad.len(),
            sweep: "clockwise seen from above; firing k at k/(firings_per_revolution*rotation_hz) s looks at azimuth pi - 2 pi k/firings (starts backwards); all beams of a firing share its time",
            range_sigma_m: cfg.lidar_range_sigma_m,
        },
        frames: [
            "world: ENU-like local frame of the path (KITTI: x = cam0 z, y = -cam0 x of frame 0, z up; ground plane z = 0)",
            "body (IMU): x forward, y right, z down",
            "lidar: x forward, y left, z up",
        ],
        body_from_lidar: rows(body_from_lidar.to_affine().into()),
        world_from_lidar0: rows(world_from_lidar0.to_affine().into()),
        imu: ImuMeta {
            file: "imu.csv",
            rate_hz: cfg.imu_rate_hz,
            frame: "body",
            noise: imu_noise,
            biases_file: "truth/imu_biases.csv",
            bias_model: "measured = true + bias_k + white_k (white sigma = density * sqrt(rate)); bias_{k+1} = bias_k + walk * sqrt(dt) * n",
            gravity_mps2: GRAVITY_MPS2,
        },
        degraded,
        path_source: world.samples.source.clone(),
        path: "KITTI cam0 poses to ground: x fwd = cam z, y left = -cam x; elevation dropped; heading from cam z; Gaussian smoothing (sigma 2 poses), 10 Hz cubic B-spline; roll/pitch sway 0.3 deg",
        config: cfg.clone(),
    }
}

fn write_sequence_project(world: &SequenceWorld, out_dir: &Path, truth_path: &Path) -> Result<PathBuf> {
    let project = Project {
        datasets: vec![Dataset { name: "sim_sequence".into(), platform: "mms_car".into(), date: "2026-06-01".into() }],
        trajectory: TrajectorySpec {
            path: truth_path.to_path_buf(),
            format: TrajectoryFormat::Tum,
            ..TrajectorySpec::default()
        },
        lidars: vec![LidarSpec {
            name: world.lidar.name.clone(),
            paths: vec![out_dir.join("velodyne/*.bin")],
            format: "kitti_bin".into(),
            mounting: MountingSpec::from_mounting(&world.lidar.mounting),
            clock_offset_s: 0.0,
        }],
        cameras: Vec::new(),
    };
    let path = out_dir.join("project.toml");
    project.save(&path)?;
    Ok(path)
}
