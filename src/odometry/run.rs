//! A whole odometry run over a KITTI-style sequence: the IMU log checked against the scans, every
//! scan through [`Odometry`], and the outputs (trajectory in KITTI and TUM form, the streamed map,
//! the per-scan log) written atomically into one folder. The CLI and the Python bindings call it.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::mpsc::sync_channel;
use std::time::Instant;

use glam::DVec3;
use serde::Serialize;

use super::config::OdometryConfig;
use super::imu_log::{ImuLog, ImuLogWarnings};
use super::imu_motion::ImuMotion;
use super::map_writer::MapWriter;
use super::pipeline::Odometry;
use super::scan_record::{ScanRecord, ScanStatus};
use super::sequence::KittiSequence;
use crate::io::AtomicFile;
use crate::trajectory::{kitti::write_kitti, tum::write_tum, Trajectory};
use crate::{Error, Result};

/// The files a run writes into its output folder.
pub const ODOMETRY_OUTPUTS: [&str; 4] = ["trajectory.kitti.txt", "trajectory.tum", "map.laz", "scans.jsonl"];

/// Scans read ahead of the one being processed (the reader runs beside the registration).
const READ_AHEAD_SCANS: usize = 2;

/// Which IMU log a run uses.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum ImuSource {
    /// The sequence's `imu.csv`, when it has one.
    #[default]
    Sequence,
    /// This file.
    File(PathBuf),
    /// None: LiDAR-only, constant-velocity prediction.
    None,
}

/// Options of [`run_odometry`].
#[derive(Debug, Clone, PartialEq)]
pub struct OdometryRunOptions {
    /// The pipeline's options.
    pub config: OdometryConfig,
    /// The IMU log.
    pub imu: ImuSource,
    /// Voxel of the merged map written to `map.laz`, metres.
    pub output_voxel_m: f64,
    /// Process only the first N scans (None = all).
    pub scans: Option<usize>,
}

impl Default for OdometryRunOptions {
    fn default() -> Self {
        Self { config: OdometryConfig::default(), imu: ImuSource::Sequence, output_voxel_m: 0.2, scans: None }
    }
}

/// What a run did (the CLI's `--json` summary).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OdometryRunSummary {
    pub input: PathBuf,
    pub out: PathBuf,
    /// `lidar_inertial` or `lidar_only`.
    pub mode: &'static str,
    pub imu: Option<PathBuf>,
    pub deskew: bool,
    pub scans: usize,
    /// Scans with a registered pose (the first included).
    pub accepted: usize,
    /// Scans registered against the map (the first excluded).
    pub registered: usize,
    pub rejected: usize,
    pub skipped: usize,
    pub deskewed: usize,
    pub imu_warnings: Option<ImuLogWarnings>,
    pub map_points: u64,
    pub map_cells_held_max: usize,
    pub elapsed_s: f64,
    pub seconds_per_scan: f64,
    pub outputs: [&'static str; 4],
}

impl OdometryRunSummary {
    /// True when a sequence of several scans had none registered after the first (a useless
    /// trajectory: callers report it as a failure).
    pub fn nothing_registered(&self) -> bool {
        self.registered == 0 && self.scans > 1
    }
}

/// The IMU filter of a run, after checking that its log covers the scans.
fn open_imu(seq: &KittiSequence, path: &Path, count: usize) -> Result<(ImuMotion, ImuLogWarnings)> {
    let log = ImuLog::read_csv(path, seq.info.time_origin_s)?;
    let (first, last) = log.span_s();
    let (t0, t1) = (seq.times_s[0], seq.times_s[count - 1]);
    if last < t0 || first > t1 {
        return Err(Error::format(
            path,
            None,
            format!(
                "the IMU log spans [{first:.3}, {last:.3}] s of the sequence's time base (after time_origin_s {}), \
                 which misses every scan ([{t0:.3}, {t1:.3}] s): wrong file or time base?",
                seq.info.time_origin_s
            ),
        ));
    }
    let body_from_lidar = seq.info.body_from_lidar.ok_or_else(|| {
        Error::format(&seq.dir, None, "IMU odometry needs body_from_lidar in sequence.json (or use LiDAR-only mode)")
    })?;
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
    Ok((ImuMotion::new(log, body_from_lidar, noise), w))
}

/// Odometry over `seq` into `out_dir` (created; its output files replaced atomically), calling
/// `on_scan` after each scan. Returns the summary and the trajectory (one `lidar0_from_lidar` pose
/// per scan at its `times.txt` time). A run that registers nothing after the first scan still
/// writes its outputs: see [`OdometryRunSummary::nothing_registered`].
pub fn run_odometry(
    seq: &KittiSequence,
    out_dir: &Path,
    options: &OdometryRunOptions,
    on_scan: &mut dyn FnMut(&ScanRecord),
) -> Result<(OdometryRunSummary, Trajectory)> {
    crate::io::check_output_dir(out_dir)?;
    std::fs::create_dir_all(out_dir).map_err(|e| Error::io(out_dir, e))?;
    let count = options.scans.map_or(seq.times_s.len(), |n| n.min(seq.times_s.len()));
    if count == 0 {
        return Err(Error::InvalidInput("odometry of zero scans".into()));
    }
    let imu_path = match &options.imu {
        ImuSource::Sequence => seq.imu_path.clone(),
        ImuSource::File(p) => Some(p.clone()),
        ImuSource::None => None,
    };
    let (imu, imu_warnings) = match &imu_path {
        Some(path) => open_imu(seq, path, count).map(|(m, w)| (Some(m), Some(w)))?,
        None => (None, None),
    };
    let mode = if imu.is_some() { "lidar_inertial" } else { "lidar_only" };
    let mut odometry = Odometry::new(options.config.clone(), imu)?;
    let map_range_m = options.config.max_range_m + 10.0;
    let map = MapWriter::create(&out_dir.join("map.laz"), options.output_voxel_m, map_range_m)?;
    let log_path = out_dir.join("scans.jsonl");
    let log_file = AtomicFile::create(&log_path)?;
    let mut log = std::io::BufWriter::new(log_file.try_clone_file()?);
    let log_error = |e: std::io::Error| Error::io(&log_path, e);
    let started = Instant::now();
    let (mut poses, mut counts, mut deskewed) = (Vec::with_capacity(count), [0usize; 4], 0);
    let map = std::thread::scope(|scope| -> Result<MapWriter> {
        // Scans are read (and the map written) on their own threads, beside the registration;
        // the order of everything is the scans' order, so the outputs do not depend on timing.
        let (scan_tx, scans) = sync_channel(READ_AHEAD_SCANS);
        scope.spawn(move || {
            for k in 0..count {
                if scan_tx.send(seq.read_scan(k)).is_err() {
                    break;
                }
            }
        });
        let (map_tx, map_rx) = sync_channel::<(Vec<DVec3>, Vec<f32>, DVec3)>(1);
        let writer = scope.spawn(move || -> Result<MapWriter> {
            let mut map = map;
            for (points, reflectance, sensor_m) in map_rx {
                map.add(&points, &reflectance, sensor_m)?;
            }
            Ok(map)
        });
        for (k, scan) in scans.into_iter().enumerate() {
            let out = odometry.process(k, seq.times_s[k], scan)?;
            let r = &out.record;
            counts[r.status as usize] += 1;
            deskewed += usize::from(r.deskewed);
            if let (ScanStatus::Skipped | ScanStatus::Rejected, Some(reason)) = (r.status, &r.reason) {
                tracing::warn!("scan {k}: {:?}: {reason}", r.status);
            }
            serde_json::to_writer(&mut log, r).map_err(|e| log_error(e.into()))?;
            log.write_all(b"\n").map_err(log_error)?;
            poses.push(r.world_from_lidar);
            on_scan(r);
            if !out.points_in_world_m.is_empty() {
                let sensor_m = r.world_from_lidar.translation;
                // A closed channel means the writer failed: its error comes out of the join below.
                if map_tx.send((out.points_in_world_m, out.reflectance, sensor_m)).is_err() {
                    break;
                }
            }
        }
        drop(map_tx);
        writer.join().map_err(|_| Error::InvalidInput("the map writer thread panicked".into()))?
    })?;
    let elapsed_s = started.elapsed().as_secs_f64();
    log.flush().map_err(log_error)?;
    drop(log);
    log_file.commit()?;
    let trajectory = Trajectory::new(seq.times_s[..count].to_vec(), poses)?;
    write_kitti(&out_dir.join("trajectory.kitti.txt"), &trajectory)?;
    write_tum(&out_dir.join("trajectory.tum"), &trajectory)?;
    let map_cells_held_max = map.most_cells_held();
    let map_points = map.finish()?;
    let [first, accepted, rejected, skipped] = counts;
    let summary = OdometryRunSummary {
        input: seq.dir.clone(),
        out: out_dir.to_path_buf(),
        mode,
        imu: imu_path,
        deskew: options.config.deskew,
        scans: count,
        accepted: accepted + first,
        registered: accepted,
        rejected,
        skipped,
        deskewed,
        imu_warnings,
        map_points,
        map_cells_held_max,
        elapsed_s,
        seconds_per_scan: elapsed_s / count as f64,
        outputs: ODOMETRY_OUTPUTS,
    };
    Ok((summary, trajectory))
}
