//! The world of a simulated sequence: a path (KITTI 00 excerpt or the corridor), its replayed
//! motion, the street laid along it with the degraded stretch, and the LiDAR on the roof.

use std::path::PathBuf;

use glam::{DVec2, DVec3};
use serde::Serialize;

use super::lidar::LidarModel;
use super::path_index::PathIndex;
use super::path_layout::{lay_path_scene, DegradeKind, DegradedStretch, PathLayoutConfig};
use super::path_motion::{PathMotion, PathMotionOptions};
use super::path_scene::PathScene;
use super::path_source::{arc_lengths_m, corridor_path, kitti_path, unwrap_rad, PathSamples};
use super::rig::SimLidar;
use crate::geometry::Mounting;
use crate::{Error, Result};

/// Which path the sequence drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "snake_case")]
pub enum SequencePath {
    /// The KITTI odometry 00 ground truth (evo's test data), an excerpt by arc length.
    Kitti00,
    /// The straight corridor drive (10 m/s with weave and speed variation).
    Corridor,
}

/// Which spinning LiDAR is on the roof.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "snake_case")]
pub enum SequenceLidar {
    Vlp16,
    Hdl64,
}

/// Everything a sequence can vary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SequenceConfig {
    pub path: SequencePath,
    /// KITTI poses and times files (for `Kitti00`).
    pub kitti_poses: PathBuf,
    pub kitti_times: PathBuf,
    pub lidar: SequenceLidar,
    pub imu_rate_hz: f64,
    pub imu_noise: bool,
    pub lidar_range_sigma_m: f64,
    /// One degraded stretch at the straightest part of the drive, or none.
    pub degrade: Option<DegradeKind>,
    /// Length of the degraded stretch, metres (at most 40 % of the drive).
    pub degrade_length_m: f64,
    /// Drive length and start along the source path, metres.
    pub length_m: f64,
    pub path_offset_m: f64,
    pub seed: u64,
    /// GPS seconds of week of the first sweep start.
    pub start_time_s: f64,
    /// Write only this many scans (tests); None = the whole drive.
    pub max_scans: Option<u64>,
}

impl SequenceConfig {
    /// Defaults: a 1 km KITTI 00 excerpt from its start, VLP-16, IMU at 200 Hz with MEMS noise,
    /// KITTI files under `data_dir` (GEORAY_DATA).
    pub fn kitti00(data_dir: &std::path::Path) -> Self {
        let dir = data_dir.join("evo_test_trajectories");
        Self {
            path: SequencePath::Kitti00,
            kitti_poses: dir.join("KITTI_00_gt.txt"),
            kitti_times: dir.join("KITTI_00_gt_times.txt"),
            lidar: SequenceLidar::Vlp16,
            imu_rate_hz: 200.0,
            imu_noise: true,
            lidar_range_sigma_m: 0.0,
            degrade: None,
            degrade_length_m: 250.0,
            length_m: 1000.0,
            path_offset_m: 0.0,
            seed: 1,
            start_time_s: 302_400.0,
            max_scans: None,
        }
    }
}

/// The built world of a sequence.
pub struct SequenceWorld {
    pub scene: PathScene,
    pub motion: PathMotion,
    pub lidar: SimLidar,
    pub samples: PathSamples,
    pub degraded: Vec<DegradedStretch>,
    /// GPS times of the drive's start (first sweep start) and end.
    pub start_s: f64,
    pub end_s: f64,
    /// Drive polyline sampled every 0.05 s: GPS times and stations (arc length from the start).
    pub drive_times_s: Vec<f64>,
    pub drive_stations_m: Vec<f64>,
}

/// Straight run added before and after the drive so the first and last scans see a street.
const EXTENSION_M: f64 = 130.0;

impl SequenceWorld {
    /// GPS time at which the drive reaches `station_m` (clamped to the drive).
    pub fn time_at_station(&self, station_m: f64) -> f64 {
        let i = self.drive_stations_m.partition_point(|&s| s < station_m).min(self.drive_times_s.len() - 1);
        self.drive_times_s[i]
    }
}

/// The straightest window of `window_m` within the middle 70 % of a drive: least heading range.
fn straightest_window(stations_m: &[f64], yaw_rad: &[f64], window_m: f64) -> [f64; 2] {
    let total = stations_m.last().copied().unwrap_or(0.0);
    let (lo, hi) = (0.15 * total, (0.85 * total - window_m).max(0.15 * total));
    let mut best = (f64::INFINITY, lo);
    let mut s0 = lo;
    while s0 <= hi + 1e-9 {
        let a = stations_m.partition_point(|&s| s < s0);
        let b = stations_m.partition_point(|&s| s <= s0 + window_m);
        let w = &yaw_rad[a..b.max(a + 1).min(yaw_rad.len())];
        let range =
            w.iter().copied().fold(f64::NEG_INFINITY, f64::max) - w.iter().copied().fold(f64::INFINITY, f64::min);
        if range < best.0 {
            best = (range, s0);
        }
        s0 += 5.0;
    }
    [best.1, best.1 + window_m]
}

/// Build the sequence's world (no files written).
pub fn build_sequence_world(cfg: &SequenceConfig) -> Result<SequenceWorld> {
    if !(cfg.length_m.is_finite() && cfg.length_m >= 20.0) {
        return Err(Error::InvalidInput(format!("sequence length {} m: at least 20 m", cfg.length_m)));
    }
    let samples = match cfg.path {
        SequencePath::Kitti00 => kitti_path(&cfg.kitti_poses, &cfg.kitti_times, cfg.path_offset_m, cfg.length_m, 10)?,
        SequencePath::Corridor => corridor_path(cfg.length_m),
    };
    let options = match cfg.path {
        SequencePath::Kitti00 => PathMotionOptions::default(),
        SequencePath::Corridor => PathMotionOptions { smoothing_sigma_samples: 0.0, ..Default::default() },
    };
    let motion = PathMotion::new(&samples, cfg.start_time_s, options);
    let (start_s, end_s) = (cfg.start_time_s, cfg.start_time_s + samples.end_time_s);
    let n = ((end_s - start_s) / 0.05).ceil() as usize + 1;
    let drive_times_s: Vec<f64> = (0..n).map(|k| (start_s + k as f64 * 0.05).min(end_s)).collect();
    let drive_xy: Vec<DVec2> = drive_times_s.iter().map(|&t| motion.ground_xy_m(t)).collect();
    let drive_stations_m = arc_lengths_m(&drive_xy);
    let mut drive_yaw: Vec<f64> = drive_times_s.iter().map(|&t| motion.yaw_rad(t)).collect();
    unwrap_rad(&mut drive_yaw);
    // The street's polyline: straight extensions along the end headings, then the drive.
    let ext = |t: f64, sign: f64| {
        let p = motion.ground_xy_m(t);
        let dir = DVec2::from_angle(motion.yaw_rad(t));
        (1..=(EXTENSION_M as usize)).map(move |k| p + dir * (sign * k as f64))
    };
    let mut street: Vec<DVec2> = ext(start_s, -1.0).collect::<Vec<_>>().into_iter().rev().collect();
    street.extend(drive_xy.iter().copied());
    street.extend(ext(end_s, 1.0));
    let road = PathIndex::new(&street, 1.0, -EXTENSION_M);
    let total_m = drive_stations_m.last().copied().unwrap_or(0.0);
    let degraded: Vec<DegradedStretch> = cfg
        .degrade
        .map(|kind| {
            let window = cfg.degrade_length_m.min(0.4 * total_m);
            DegradedStretch { kind, station_m: straightest_window(&drive_stations_m, &drive_yaw, window) }
        })
        .into_iter()
        .collect();
    let layout = PathLayoutConfig { seed: cfg.seed, degraded: degraded.clone(), ..Default::default() };
    let scene = lay_path_scene(road, &layout);
    let (model, name) = match cfg.lidar {
        SequenceLidar::Vlp16 => (LidarModel::vlp16(), "vlp16"),
        SequenceLidar::Hdl64 => (LidarModel::hdl64e(), "hdl64"),
    };
    let lidar = SimLidar {
        name: name.into(),
        model,
        mounting: Mounting {
            lever_arm_m: DVec3::new(0.2, 0.0, -0.6),
            base_rotation: LidarModel::base_rotation(),
            boresight_rad: DVec3::ZERO,
        },
    };
    Ok(SequenceWorld { scene, motion, lidar, samples, degraded, start_s, end_s, drive_times_s, drive_stations_m })
}
