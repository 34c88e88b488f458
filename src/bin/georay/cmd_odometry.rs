//! `georay odometry INPUT --out DIR`: LiDAR(-inertial) odometry of a KITTI-style sequence (its folder or
//! a project file naming its scans).

use std::path::PathBuf;

use georay::odometry::{run_odometry, ImuSource, KittiSequence, OdometryConfig, OdometryRunOptions};

use crate::exit_code::{self, Exit};

/// Arguments of `georay odometry`.
#[derive(clap::Args)]
#[command(after_help = "Input: a KITTI-style folder, or a georay project file (TOML) whose [[lidars]] entry \
(format kitti_bin) lists the folder's scans: its mounting is body_from_lidar (it must agree with sequence.json's \
when both give one), its clock_offset_s is added to time_origin_s, and times.txt, sequence.json and imu.csv are \
read from the scans' folder's parent (SEQ/velodyne/*.bin) or the scans' folder. The folder holds velodyne/NNNNNN.bin (float32 x y z reflectance, LiDAR \
frame), times.txt (sweep-start time of each scan, s), optionally velodyne/NNNNNN.time (one little-endian \
float32 per point: seconds after the sweep start), sequence.json (time_origin_s: the IMU time of times.txt's \
zero; body_from_lidar: 4x4 matrix or {translation_m, rotation_xyzw}; imu_noise densities) and imu.csv \
(time_s,gyro_x_radps,gyro_y_radps,gyro_z_radps,accel_x_mps2,accel_y_mps2,accel_z_mps2, body frame). \
Outputs in DIR (each replaced atomically): trajectory.kitti.txt (one lidar0_from_lidar row per scan of times.txt, \
missing and rejected scans by prediction), trajectory.tum (times.txt times), map.laz (voxel centroids of the \
accepted deskewed scans, streamed), scans.jsonl (one JSON object per scan: status first/accepted/rejected/skipped, \
reason, registration iterations / fitness / RMSE, steps, corrections). Exit 4 when no scan after the first was \
accepted.")]
pub struct Args {
    /// The sequence folder, or a project file (.toml) listing its scans.
    input: PathBuf,
    /// The project's LiDAR to use, by name (project input with several LiDARs).
    #[arg(long, value_name = "NAME")]
    lidar: Option<String>,
    /// Output folder (created when missing).
    #[arg(long)]
    out: PathBuf,
    /// IMU log (default: imu.csv in the sequence folder, when there is one).
    #[arg(long, value_name = "IMU.csv")]
    imu: Option<PathBuf>,
    /// Ignore the IMU: predict each scan by constant velocity.
    #[arg(long)]
    lidar_only: bool,
    /// Do not motion-compensate the sweeps (even when .time files exist).
    #[arg(long)]
    no_deskew: bool,
    /// Base voxel of the multi-scale ICP, metres (stages at 2.5, 1.5 and 1.0 times it).
    #[arg(long, default_value_t = 0.5)]
    voxel_m: f64,
    /// Local-map voxel, metres (at most 20 points each, dropped beyond --max-range-m of the sensor).
    #[arg(long, default_value_t = 1.0)]
    map_voxel_m: f64,
    /// Points farther than this from the sensor are dropped, metres.
    #[arg(long, default_value_t = 100.0)]
    max_range_m: f64,
    /// Points closer than this are dropped (the vehicle), metres.
    #[arg(long, default_value_t = 2.0)]
    min_range_m: f64,
    /// Voxel of the merged map written to map.laz, metres.
    #[arg(long, default_value_t = 0.2)]
    output_voxel_m: f64,
    /// Process only the first N scans.
    #[arg(long, value_name = "N")]
    scans: Option<usize>,
    /// Print a JSON summary instead of text.
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let seq = KittiSequence::open_input(&args.input, args.lidar.as_deref())?;
    let config = OdometryConfig {
        registration_voxel_m: args.voxel_m,
        scan_voxel_m: args.voxel_m,
        map_voxel_m: args.map_voxel_m,
        max_range_m: args.max_range_m,
        map_max_distance_m: args.max_range_m,
        min_range_m: args.min_range_m,
        deskew: !args.no_deskew,
        ..OdometryConfig::default()
    };
    let imu = match (args.lidar_only, &args.imu) {
        (true, _) => ImuSource::None,
        (false, Some(path)) => ImuSource::File(path.clone()),
        (false, None) => ImuSource::Sequence,
    };
    let options = OdometryRunOptions { config, imu, output_voxel_m: args.output_voxel_m, scans: args.scans };
    let bar = crate::progress::bar(!args.json);
    bar.set_length(args.scans.map_or(seq.times_s.len(), |n| n.min(seq.times_s.len())) as u64);
    let (mut summary, _) = run_odometry(&seq, &args.out, &options, &mut |_| bar.inc(1))?;
    // The path given (a project file or a sequence folder), not the folder the scans were found in.
    summary.input = args.input.clone();
    bar.finish_and_clear();
    if args.json {
        crate::emit(&serde_json::to_string_pretty(&summary)?)?;
    } else {
        crate::emit(&format!(
            "{} scans ({}): {} accepted, {} rejected, {} skipped, {} deskewed; {} map points; {:.1} ms per scan\nwrote {}",
            summary.scans,
            summary.mode,
            summary.accepted,
            summary.rejected,
            summary.skipped,
            summary.deskewed,
            summary.map_points,
            1e3 * summary.seconds_per_scan,
            args.out.display()
        ))?;
    }
    if summary.nothing_registered() {
        return Err(Exit {
            code: exit_code::NOTHING_PRODUCED,
            message: format!(
                "no scan after the first was registered ({} rejected, {} skipped): see {}",
                summary.rejected,
                summary.skipped,
                args.out.join("scans.jsonl").display()
            ),
        }
        .into());
    }
    Ok(())
}
