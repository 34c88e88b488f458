//! `georay odometry` on broken sequences: missing, corrupt and empty scans mid-sequence, a
//! disordered IMU log with gaps, an IMU log that misses the scans, and bad files.

use std::path::Path;
use std::process::Command;

use georay::trajectory::kitti::read_kitti;

use super::odometry_fixture::{drift, write_sequence, Drive};

const BIN: &str = env!("CARGO_BIN_EXE_georay");

fn odometry(input: &Path, out: &Path) -> std::process::Output {
    Command::new(BIN).arg("odometry").arg(input).arg("--out").arg(out).arg("--json").output().unwrap()
}

#[test]
fn odometry_skips_broken_scans_and_counts_imu_disorder() {
    let dir = tempfile::tempdir().unwrap();
    let truth = write_sequence(dir.path(), &Drive { scans: 16, ..Drive::default() });
    let velodyne = dir.path().join("velodyne");
    std::fs::remove_file(velodyne.join("000004.bin")).unwrap();
    std::fs::write(velodyne.join("000008.bin"), [0u8; 10]).unwrap();
    std::fs::write(velodyne.join("000011.bin"), []).unwrap();
    // A .time file that does not match its scan: the scan is used without deskewing.
    std::fs::write(velodyne.join("000006.time"), [0u8; 8]).unwrap();
    // IMU: two samples swapped, one repeated, 0.15 s missing.
    let imu = std::fs::read_to_string(dir.path().join("imu.csv")).unwrap();
    let mut lines: Vec<&str> = imu.lines().collect();
    lines.swap(100, 101);
    let repeated = lines[150];
    lines.insert(150, repeated);
    lines.drain(250..280);
    std::fs::write(dir.path().join("imu.csv"), lines.join("\n") + "\n").unwrap();
    let out = tempfile::tempdir().unwrap();
    let o = odometry(dir.path(), out.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!((s["skipped"].as_u64(), s["scans"].as_u64()), (Some(3), Some(16)), "{s}");
    assert_eq!(s["deskewed"], 11, "15 scans after the first, 3 skipped, 1 with a bad .time: {s}");
    let w = &s["imu_warnings"];
    assert_eq!(
        (w["out_of_order"].as_u64(), w["duplicates"].as_u64(), w["gaps"].as_u64()),
        (Some(1), Some(1), Some(1)),
        "{s}"
    );
    let log: Vec<serde_json::Value> = std::fs::read_to_string(out.path().join("scans.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    for (k, what) in [(4, "000004.bin"), (8, "multiple of 16"), (11, "empty scan")] {
        assert_eq!(log[k]["status"], "skipped", "scan {k}: {}", log[k]);
        assert!(log[k]["reason"].as_str().unwrap().contains(what), "scan {k}: {}", log[k]);
    }
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("scan 4") && stderr.contains("out of time order"), "warnings on stderr: {stderr}");
    // The trajectory goes on through them by prediction: one row per scan, no jump.
    let poses = read_kitti(&out.path().join("trajectory.kitti.txt"), None).unwrap().poses().to_vec();
    let (end_pct, worst_step_m) = drift(&truth, &poses);
    assert!(end_pct < 2.0 && worst_step_m < 0.3, "end drift {end_pct:.3} %, worst step error {worst_step_m:.3} m");
}

#[test]
fn odometry_refuses_an_imu_log_that_misses_the_scans_and_bad_files() {
    let dir = tempfile::tempdir().unwrap();
    write_sequence(dir.path(), &Drive { scans: 3, ..Drive::default() });
    let imu_path = dir.path().join("imu.csv");
    let imu = std::fs::read_to_string(&imu_path).unwrap();
    let out = tempfile::tempdir().unwrap();
    let expect_bad_input = |needle: &str| {
        let o = odometry(dir.path(), out.path());
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(3), "{stderr}");
        assert!(stderr.contains(needle) && !stderr.contains("panicked"), "expected {needle:?} in: {stderr}");
    };
    // Every stamp an hour late: the log's span misses every scan.
    let shifted: String = imu
        .lines()
        .map(|l| match l.split_once(',') {
            Some((t, rest)) if t.parse::<f64>().is_ok() => format!("{},{rest}\n", t.parse::<f64>().unwrap() + 3600.0),
            _ => format!("{l}\n"),
        })
        .collect();
    std::fs::write(&imu_path, shifted).unwrap();
    expect_bad_input("misses every scan");
    let mut broken: Vec<String> = imu.lines().map(str::to_string).collect();
    broken[5] = broken[5].replacen(',', ",x", 1);
    std::fs::write(&imu_path, broken.join("\n")).unwrap();
    expect_bad_input("imu.csv (record 5): line 6");
    std::fs::write(&imu_path, &imu).unwrap();
    std::fs::write(dir.path().join("sequence.json"), "{\"time_origin_s\": 302400.0}").unwrap();
    expect_bad_input("body_from_lidar");
    std::fs::write(dir.path().join("times.txt"), "0.0\n0.1\n0.1\n").unwrap();
    expect_bad_input("scan times must increase");
    std::fs::remove_file(dir.path().join("times.txt")).unwrap();
    expect_bad_input("no times.txt");
}
