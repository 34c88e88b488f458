//! `georay odometry SEQUENCE --out DIR`: LiDAR(-inertial) odometry of a KITTI-style sequence.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;
use georay::io::AtomicFile;
use georay::odometry::{ImuLog, ImuMotion, KittiSequence, MapWriter, Odometry, OdometryConfig, ScanStatus};
use georay::trajectory::{kitti::write_kitti, tum::write_tum, Trajectory};

use crate::exit_code::{self, Exit};

/// Arguments of `georay odometry`.
#[derive(clap::Args)]
#[command(after_help = "Input: a KITTI-style folder with velodyne/NNNNNN.bin (float32 x y z reflectance, LiDAR \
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
    /// The sequence folder.
    input: PathBuf,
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
    let seq = KittiSequence::open(&args.input)?;
    georay::io::check_output_dir(&args.out)?;
    std::fs::create_dir_all(&args.out).with_context(|| format!("cannot create {}", args.out.display()))?;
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
    let count = args.scans.map_or(seq.times_s.len(), |n| n.min(seq.times_s.len()));
    let imu_path = if args.lidar_only { None } else { args.imu.clone().or_else(|| seq.imu_path.clone()) };
    let mut imu_warnings = None;
    let imu = match &imu_path {
        None => None,
        Some(path) => {
            let log = ImuLog::read_csv(path, seq.info.time_origin_s)?;
            let (first, last) = log.span_s();
            let (t0, t1) = (seq.times_s[0], seq.times_s[count - 1]);
            if last < t0 || first > t1 {
                return Err(georay::Error::format(
                    path,
                    None,
                    format!(
                        "the IMU log spans [{first:.3}, {last:.3}] s of the sequence's time base (after time_origin_s \
                         {}), which misses every scan ([{t0:.3}, {t1:.3}] s): wrong file or time base?",
                        seq.info.time_origin_s
                    ),
                )
                .into());
            }
            let body_from_lidar = seq.info.body_from_lidar.ok_or_else(|| {
                georay::Error::format(
                    &seq.dir,
                    None,
                    "IMU odometry needs body_from_lidar in sequence.json (or use --lidar-only)",
                )
            })?;
            imu_warnings = Some(log.warnings);
            let w = log.warnings;
            if w.out_of_order + w.duplicates + w.gaps > 0 {
                tracing::warn!(
                    "{}: {} samples out of time order and {} repeated stamps dropped; {} gaps over {:.3} s (longest {:.3} s)",
                    path.display(),
                    w.out_of_order,
                    w.duplicates,
                    w.gaps,
                    w.gap_threshold_s,
                    w.longest_gap_s
                );
            }
            let noise = seq.info.imu_noise.unwrap_or_default();
            Some(ImuMotion::new(log, body_from_lidar, noise))
        }
    };
    let mode = if imu.is_some() { "lidar_inertial" } else { "lidar_only" };
    let mut odometry = Odometry::new(config.clone(), imu)?;
    let map_path = args.out.join("map.laz");
    let mut map = MapWriter::create(&map_path, args.output_voxel_m, args.max_range_m + 10.0)?;
    let log_path = args.out.join("scans.jsonl");
    let log_file = AtomicFile::create(&log_path)?;
    let mut log = std::io::BufWriter::new(log_file.try_clone_file()?);
    let bar = crate::progress::bar(!args.json);
    bar.set_length(count as u64);
    let started = std::time::Instant::now();
    let (mut poses, mut counts) = (Vec::with_capacity(count), [0usize; 4]);
    let mut deskewed = 0;
    for k in 0..count {
        let out = odometry.process(k, seq.times_s[k], seq.read_scan(k))?;
        let r = &out.record;
        counts[r.status as usize] += 1;
        deskewed += usize::from(r.deskewed);
        if let (ScanStatus::Skipped | ScanStatus::Rejected, Some(reason)) = (r.status, &r.reason) {
            tracing::warn!("scan {k}: {:?}: {reason}", r.status);
        }
        if !out.points_in_world_m.is_empty() {
            map.add(&out.points_in_world_m, &out.reflectance, r.world_from_lidar.translation)?;
        }
        serde_json::to_writer(&mut log, r)?;
        log.write_all(b"\n").with_context(|| log_path.display().to_string())?;
        poses.push(r.world_from_lidar);
        bar.inc(1);
    }
    bar.finish_and_clear();
    let elapsed_s = started.elapsed().as_secs_f64();
    log.flush().with_context(|| log_path.display().to_string())?;
    drop(log);
    log_file.commit()?;
    let trajectory = Trajectory::new(seq.times_s[..count].to_vec(), poses)?;
    write_kitti(&args.out.join("trajectory.kitti.txt"), &trajectory)?;
    write_tum(&args.out.join("trajectory.tum"), &trajectory)?;
    let most_cells = map.most_cells_held();
    let map_points = map.finish()?;
    let [first, accepted, rejected, skipped] = counts;
    let summary = serde_json::json!({
        "input": args.input, "out": args.out, "mode": mode, "imu": imu_path, "deskew": config.deskew,
        "scans": count, "accepted": accepted + first, "rejected": rejected, "skipped": skipped, "deskewed": deskewed,
        "imu_warnings": imu_warnings, "map_points": map_points, "map_cells_held_max": most_cells,
        "elapsed_s": elapsed_s, "seconds_per_scan": elapsed_s / count as f64,
        "outputs": ["trajectory.kitti.txt", "trajectory.tum", "map.laz", "scans.jsonl"],
    });
    if args.json {
        crate::emit(&serde_json::to_string_pretty(&summary)?)?;
    } else {
        crate::emit(&format!(
            "{count} scans ({mode}): {} accepted, {rejected} rejected, {skipped} skipped, {deskewed} deskewed; \
             {map_points} map points; {:.1} ms per scan\nwrote {}",
            accepted + first,
            1e3 * elapsed_s / count as f64,
            args.out.display()
        ))?;
    }
    if accepted == 0 && count > 1 {
        return Err(Exit {
            code: exit_code::NOTHING_PRODUCED,
            message: format!(
                "no scan after the first was registered ({rejected} rejected, {skipped} skipped): see {}",
                log_path.display()
            ),
        }
        .into());
    }
    Ok(())
}
