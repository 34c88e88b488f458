//! `georay odometry` on short simulated sequences with exact truth: drift bounds, deskewing, IMU
//! against constant velocity, thread-count determinism and bad input.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use georay::geometry::Pose;
use georay::trajectory::kitti::read_kitti;

use super::odometry_fixture::{drift, errors, write_sequence, Drive};

const BIN: &str = env!("CARGO_BIN_EXE_georay");

/// A sequence written once per test binary: its folder (kept) and truth.
fn sequence(cell: &'static OnceLock<(PathBuf, Vec<Pose>)>, drive: Drive) -> &'static (PathBuf, Vec<Pose>) {
    cell.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap().keep();
        let truth = write_sequence(&dir, &drive);
        (dir, truth)
    })
}

/// The gentle drive (0.4 m weave, 10 m/s).
fn gentle() -> &'static (PathBuf, Vec<Pose>) {
    static CELL: OnceLock<(PathBuf, Vec<Pose>)> = OnceLock::new();
    sequence(&CELL, Drive { scans: 20, ..Drive::default() })
}

/// A fast-turning drive: 2.5 m weave every 4 s at 12 m/s (heading swings of +-21 deg, yaw rates to 33 deg/s).
fn turning() -> &'static (PathBuf, Vec<Pose>) {
    static CELL: OnceLock<(PathBuf, Vec<Pose>)> = OnceLock::new();
    sequence(
        &CELL,
        Drive { scans: 30, speed_mps: 12.0, weave_amplitude_m: 2.5, weave_period_s: 4.0, ..Drive::default() },
    )
}

/// Run `georay odometry`, returning the JSON summary (panics on failure).
fn run(input: &Path, out: &Path, extra: &[&str], threads: Option<&str>) -> serde_json::Value {
    let mut cmd = Command::new(BIN);
    cmd.arg("odometry").arg(input).arg("--out").arg(out).arg("--json").args(extra);
    if let Some(n) = threads {
        cmd.env("RAYON_NUM_THREADS", n);
    }
    let o = cmd.output().unwrap();
    assert!(o.status.success(), "georay odometry failed: {}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn estimate(out: &Path) -> Vec<Pose> {
    read_kitti(&out.join("trajectory.kitti.txt"), None).unwrap().poses().to_vec()
}

#[test]
fn odometry_drift_on_a_simulated_drive_is_below_one_percent() {
    let (seq, truth) = gentle();
    for mode in [&[][..], &["--lidar-only"][..]] {
        let out = tempfile::tempdir().unwrap();
        let summary = run(seq, out.path(), mode, None);
        let poses = estimate(out.path());
        assert_eq!(poses.len(), truth.len(), "one row per scan");
        let (end_pct, worst_step_m) = drift(truth, &poses);
        assert_eq!(summary["accepted"], truth.len(), "{mode:?}: every scan accepted: {summary}");
        assert!(
            end_pct < 1.0 && worst_step_m < 0.1,
            "{mode:?}: end drift {end_pct:.3} % of the path, worst step error {worst_step_m:.3} m"
        );
        let log = std::fs::read_to_string(out.path().join("scans.jsonl")).unwrap();
        assert_eq!(log.lines().count(), truth.len());
        assert!(summary["map_points"].as_u64().unwrap() > 1000, "the merged map has points: {summary}");
    }
}

#[test]
fn odometry_trajectory_is_byte_identical_on_one_and_two_threads() {
    let (seq, _) = gentle();
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    run(seq, a.path(), &[], Some("1"));
    run(seq, b.path(), &[], Some("2"));
    for name in ["trajectory.kitti.txt", "trajectory.tum", "scans.jsonl", "map.laz"] {
        let (x, y) = (std::fs::read(a.path().join(name)).unwrap(), std::fs::read(b.path().join(name)).unwrap());
        assert!(x == y, "{name} differs between 1 and 2 threads");
    }
}

#[test]
fn odometry_deskewing_reduces_the_error_on_a_fast_turning_drive() {
    let (seq, truth) = turning();
    let rms: Vec<f64> = [&[][..], &["--no-deskew"][..]]
        .iter()
        .map(|mode| {
            let out = tempfile::tempdir().unwrap();
            let summary = run(seq, out.path(), mode, None);
            assert_eq!(summary["deskewed"], if mode.is_empty() { truth.len() - 1 } else { 0 }, "{summary}");
            errors(truth, &estimate(out.path())).2
        })
        .collect();
    assert!(rms[0] < 0.6 * rms[1], "RMS position error: deskewed {:.3} m, not deskewed {:.3} m", rms[0], rms[1]);
}

/// Copy a sequence folder.
fn copy_sequence(from: &Path, to: &Path) {
    std::fs::create_dir_all(to.join("velodyne")).unwrap();
    for entry in std::fs::read_dir(from).unwrap().chain(std::fs::read_dir(from.join("velodyne")).unwrap()) {
        let p = entry.unwrap().path();
        if p.is_file() {
            let rel = p.strip_prefix(from).unwrap();
            std::fs::copy(&p, to.join(rel)).unwrap();
        }
    }
}

#[test]
fn odometry_imu_prediction_carries_dropped_scans_better_than_constant_velocity() {
    let (seq, truth) = turning();
    let dir = tempfile::tempdir().unwrap();
    copy_sequence(seq, dir.path());
    // Scans 18..24 dropped: six predictions in a row through a turn (the filter starts after 10 scans).
    for k in 18..24 {
        std::fs::remove_file(dir.path().join(format!("velodyne/{k:06}.bin"))).unwrap();
    }
    let error_at_drop = |extra: &[&str]| {
        let out = tempfile::tempdir().unwrap();
        let summary = run(dir.path(), out.path(), extra, None);
        assert_eq!(summary["skipped"], 6, "{summary}");
        let poses = estimate(out.path());
        // The motion from the last scan before the gap, against the truth's.
        let (t17, e17) = (truth[17].inverse(), poses[17].inverse());
        (18..24).map(|k| ((t17 * truth[k]).translation - (e17 * poses[k]).translation).length()).fold(0.0, f64::max)
    };
    let (imu, cv) = (error_at_drop(&[]), error_at_drop(&["--lidar-only"]));
    // Measured: IMU 0.286 m, constant velocity 0.372 m (0.233 / 0.374 before the local map cached
    // its normals, whose slightly different registrations before the gap seed the filter).
    assert!(imu < 0.8 * cv, "worst error of the motion into the gap: IMU {imu:.3} m, constant velocity {cv:.3} m");
}
