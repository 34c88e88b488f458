//! `georay sim --scene sequence`: a KITTI-style LiDAR + IMU drive along a path with exact truth.

use std::path::PathBuf;

use georay::sim::path_layout::DegradeKind;
use georay::sim::sequence::write_sequence;
use georay::sim::sequence_world::{SequenceConfig, SequenceLidar, SequencePath};

/// Which degraded stretch to lay (`none` = none).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum DegradeArg {
    Tunnel,
    Field,
    None,
}

/// Flags of `--scene sequence` (ignored by the other scenes).
#[derive(clap::Args)]
pub struct SequenceArgs {
    /// Sequence: the path driven (kitti00: KITTI odometry 00 ground truth from evo's test data,
    /// x forward, elevation dropped; corridor: the straight corridor drive).
    #[arg(long, value_enum, default_value = "kitti00")]
    path: SequencePath,
    /// Sequence: KITTI poses file of --path kitti00
    /// [default: $GEORAY_DATA/evo_test_trajectories/KITTI_00_gt.txt, times from KITTI_00_gt_times.txt beside it].
    #[arg(long)]
    path_poses: Option<PathBuf>,
    /// Sequence: start of the excerpt along the path's ground track, metres.
    #[arg(long, default_value_t = 0.0)]
    path_offset_m: f64,
    /// Sequence: the LiDAR (vlp16: 16 beams, 1800 steps; hdl64: HDL-64E-like, 64 beams +2..-24.8 deg, 2000 steps).
    #[arg(long, value_enum, default_value = "vlp16")]
    lidar: SequenceLidar,
    /// Sequence: IMU rate, Hz.
    #[arg(long, default_value_t = 200.0)]
    imu_hz: f64,
    /// Sequence: a degraded stretch at the straightest part of the drive (tunnel: smooth walls and
    /// ceiling; field: ground only).
    #[arg(long, value_enum, default_value = "none")]
    degrade: DegradeArg,
    /// Sequence: length of the degraded stretch, metres (at most 40 % of the drive).
    #[arg(long, default_value_t = 250.0)]
    degrade_length_m: f64,
    /// Sequence: write only the first N scans.
    #[arg(long)]
    max_scans: Option<u64>,
}

/// Run `--scene sequence`.
pub fn run(
    args: &SequenceArgs,
    out: &std::path::Path,
    length_m: f64,
    seed: u64,
    lidar_noise_m: f64,
    imu_noise: bool,
    json: bool,
) -> anyhow::Result<()> {
    anyhow::ensure!(args.imu_hz.is_finite() && (50.0..=2000.0).contains(&args.imu_hz), "--imu-hz must be 50..2000");
    anyhow::ensure!(args.path_offset_m.is_finite() && args.path_offset_m >= 0.0, "--path-offset-m must be >= 0");
    anyhow::ensure!(args.degrade_length_m.is_finite() && args.degrade_length_m > 0.0, "--degrade-length-m must be > 0");
    anyhow::ensure!(lidar_noise_m.is_finite() && lidar_noise_m >= 0.0, "--lidar-noise-m must be >= 0");
    let data = std::env::var_os("GEORAY_DATA").map_or_else(|| PathBuf::from("../shared/data"), PathBuf::from);
    let mut cfg = SequenceConfig::kitti00(&data);
    if let Some(p) = &args.path_poses {
        cfg.kitti_times =
            p.with_file_name(p.file_stem().map(|s| format!("{}_times.txt", s.to_string_lossy())).unwrap_or_default());
        cfg.kitti_poses = p.clone();
    }
    cfg.path = args.path;
    cfg.lidar = args.lidar;
    cfg.imu_rate_hz = args.imu_hz;
    cfg.imu_noise = imu_noise;
    cfg.lidar_range_sigma_m = lidar_noise_m;
    cfg.degrade = match args.degrade {
        DegradeArg::Tunnel => Some(DegradeKind::Tunnel),
        DegradeArg::Field => Some(DegradeKind::Field),
        DegradeArg::None => None,
    };
    cfg.degrade_length_m = args.degrade_length_m;
    cfg.length_m = length_m;
    cfg.path_offset_m = args.path_offset_m;
    cfg.seed = seed;
    cfg.max_scans = args.max_scans;
    georay::io::check_output_dir(out)?;
    let bar = crate::progress::bar(!json);
    if let Ok(style) = indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} scans ({per_sec}, eta {eta})") {
        bar.set_style(style);
    }
    let summary = write_sequence(&cfg, out, &mut |done, total| {
        bar.set_length(total);
        bar.set_position(done);
    })?;
    bar.finish_and_clear();
    if json {
        return crate::emit(&serde_json::to_string_pretty(&summary)?);
    }
    crate::emit(&format!(
        "wrote {} scans ({} points, {:.1} s, {} IMU samples, {} scene objects) to {}\nproject: {}",
        summary.scans,
        summary.points,
        summary.duration_s,
        summary.imu_samples,
        summary.scene_objects,
        summary.out_dir.display(),
        summary.project.display()
    ))
}
