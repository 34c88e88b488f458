//! `odometry(input, out, ...)`: LiDAR(-inertial) odometry of a KITTI-style sequence or a project
//! file's LiDAR, as `georay odometry` does (the same library run, the same outputs in `out`).

use std::path::PathBuf;

use georay::odometry::{run_odometry, ImuSource, KittiSequence, OdometryConfig, OdometryRunOptions};
use pyo3::prelude::*;

use crate::errors::{raise, IntoPy};
use crate::trajectory::Trajectory;

/// Runs odometry over `input`: a KITTI-style sequence folder (velodyne/NNNNNN.bin, times.txt,
/// optional .time files, sequence.json and imu.csv) or a project file (its LiDAR's scans; `lidar`
/// names one where it has several), and writes trajectory.kitti.txt,
/// trajectory.tum, map.laz and scans.jsonl into `out`, as `georay odometry` does. `imu`: an IMU
/// CSV (default: the sequence's imu.csv when there is one); `lidar_only` ignores the IMU;
/// `deskew=False` skips motion compensation. Returns `(summary, trajectory)`: a `georay.Result`
/// with the CLI's `--json` keys (`accepted`, `rejected`, `skipped`, `seconds_per_scan`, ...) and a
/// `georay.Trajectory` of one `lidar0_from_lidar` pose per scan. Raises `georay.DegenerateError`
/// when no scan after the first was registered (the CLI's exit 4; the outputs are written).
#[pyfunction]
#[pyo3(signature = (
    input, out, *, lidar = None, imu = None, lidar_only = false, deskew = true, voxel_m = 0.5, map_voxel_m = 1.0,
    min_range_m = 2.0, max_range_m = 100.0, output_voxel_m = 0.2, scans = None
))]
#[allow(clippy::too_many_arguments)]
pub fn odometry(
    py: Python<'_>,
    input: PathBuf,
    out: PathBuf,
    lidar: Option<String>,
    imu: Option<PathBuf>,
    lidar_only: bool,
    deskew: bool,
    voxel_m: f64,
    map_voxel_m: f64,
    min_range_m: f64,
    max_range_m: f64,
    output_voxel_m: f64,
    scans: Option<usize>,
) -> PyResult<(crate::result::Result, Trajectory)> {
    if lidar_only && imu.is_some() {
        return Err(raise("InvalidInputError", "give either imu or lidar_only=True, not both"));
    }
    if !(output_voxel_m.is_finite() && output_voxel_m > 0.0) {
        return Err(raise("InvalidInputError", format!("output_voxel_m must be positive, got {output_voxel_m}")));
    }
    let config = OdometryConfig {
        registration_voxel_m: voxel_m,
        scan_voxel_m: voxel_m,
        map_voxel_m,
        max_range_m,
        map_max_distance_m: max_range_m,
        min_range_m,
        deskew,
        ..OdometryConfig::default()
    };
    let imu = match (lidar_only, imu) {
        (true, _) => ImuSource::None,
        (false, Some(path)) => ImuSource::File(path),
        (false, None) => ImuSource::Sequence,
    };
    let options = OdometryRunOptions { config, imu, output_voxel_m, scans };
    let (mut summary, trajectory) = py
        .detach(|| -> georay::Result<_> {
            let seq = KittiSequence::open_input(&input, lidar.as_deref())?;
            run_odometry(&seq, &out, &options, &mut |_| {})
        })
        .py_err()?;
    // The path given (a project file or a folder), as the CLI reports it.
    summary.input = input;
    if summary.nothing_registered() {
        return Err(raise(
            "DegenerateError",
            format!(
                "no scan after the first was registered ({} rejected, {} skipped): see {}",
                summary.rejected,
                summary.skipped,
                out.join("scans.jsonl").display()
            ),
        ));
    }
    let summary = crate::result::Result::from_serialize(py, "odometry", &summary)?;
    Ok((summary, Trajectory { inner: trajectory, format: None }))
}
