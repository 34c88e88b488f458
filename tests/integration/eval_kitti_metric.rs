//! The KITTI odometry metric against an independent Python implementation of the devkit's
//! definition (tests/data/eval/kitti_metric_reference.py): a synthetic pair built here with the
//! script's formulas, and KITTI 00 ground truth against ORB-SLAM and S-PTAM.

use georay::eval::{kitti_metric, read_pose_series, KittiMetric, PoseMatrix};
use glam::{DMat3, DVec3};
use serde_json::Value;

use crate::common::{fixture, shared_data};

/// Relative agreement required with the Python reference.
const KITTI_REL: f64 = 1e-9;

/// The synthetic pair of kitti_metric_reference.py, formula for formula.
fn synthetic(n: usize) -> (Vec<PoseMatrix>, Vec<PoseMatrix>) {
    let (mut gt, mut est) = (Vec::new(), Vec::new());
    for i in 0..n {
        let f = i as f64;
        let r = DMat3::from_rotation_z(0.4 * (f / 250.0).sin())
            * DMat3::from_rotation_y(0.03 * (f / 90.0).sin())
            * DMat3::from_rotation_x(0.02 * (f / 70.0).cos());
        let t = DVec3::new(1.2 * f, 30.0 * (f / 300.0).sin(), 2.0 * (f / 500.0).sin());
        gt.push(PoseMatrix::new(r, t));
        let r_est =
            r * DMat3::from_rotation_z(0.003 * (f / 45.0).sin()) * DMat3::from_rotation_x(0.002 * (f / 38.0).cos());
        let t_est = 1.002 * t + DVec3::new(0.3 * (f / 40.0).sin(), 0.2 * (f / 55.0).cos(), 0.1 * (f / 33.0).sin());
        est.push(PoseMatrix::new(r_est, t_est));
    }
    (gt, est)
}

fn reference_case(name: &str) -> Value {
    let text = std::fs::read_to_string(fixture("eval/kitti_metric_reference.json")).unwrap();
    let all: Value = serde_json::from_str(&text).unwrap();
    all["cases"].as_array().unwrap().iter().find(|c| c["name"] == name).cloned().unwrap()
}

fn close(label: &str, ours: f64, want: f64) -> f64 {
    let rel = (ours - want).abs() / want.abs();
    assert!(rel <= KITTI_REL, "{label}: georay {ours}, reference {want} (relative {rel:.3e} > {KITTI_REL})");
    rel
}

/// Compares every per-length and the average figure; returns the largest relative error.
fn compare(name: &str, ours: &KittiMetric, want: &Value) -> f64 {
    let want_lengths = want["per_length"].as_array().unwrap();
    assert_eq!(ours.per_length.len(), want_lengths.len(), "{name}: segment lengths");
    let mut worst: f64 = 0.0;
    let rows =
        ours.per_length.iter().zip(want_lengths.iter()).chain(std::iter::once((&ours.average, &want["average"])));
    for (d, w) in rows {
        let label = format!("{name} {} m", d.length_m);
        assert_eq!(d.length_m, w["length_m"].as_f64().unwrap(), "{label}");
        assert_eq!(d.segments as u64, w["segments"].as_u64().unwrap(), "{label}: segment count");
        worst = worst.max(close(&format!("{label} t_err"), d.t_err_percent, w["t_err_percent"].as_f64().unwrap()));
        let r = w["r_err_deg_per_100m"].as_f64().unwrap();
        worst = worst.max(close(&format!("{label} r_err"), d.r_err_deg_per_100m, r));
        assert!((d.r_err_deg_per_m * 100.0 - d.r_err_deg_per_100m).abs() <= 1e-12 * r.abs(), "{label}: units");
    }
    worst
}

#[test]
fn kitti_metric_equals_the_devkit_definition_on_a_synthetic_drive() {
    let (gt, est) = synthetic(3000);
    let ours = kitti_metric(&gt, &est).unwrap();
    let worst = compare("synthetic", &ours, &reference_case("synthetic"));
    assert_eq!(ours.per_length.len(), 8, "a 3.6 km drive has segments of every length");
    eprintln!("KITTI metric (synthetic): largest relative error {worst:.3e} (bound {KITTI_REL})");
}

#[test]
fn kitti_metric_equals_the_devkit_definition_on_kitti_00() {
    let Some(dir) = shared_data("evo_test_trajectories") else { return };
    let gt = read_pose_series(&dir.join("KITTI_00_gt.txt"), None).unwrap();
    for name in ["KITTI_00_ORB.txt", "KITTI_00_SPTAM.txt"] {
        let est = read_pose_series(&dir.join(name), None).unwrap();
        let ours = kitti_metric(&gt.poses, &est.poses).unwrap();
        let worst = compare(name, &ours, &reference_case(name));
        eprintln!("KITTI metric ({name}): largest relative error {worst:.3e} (bound {KITTI_REL})");
    }
}

#[test]
fn kitti_metric_is_zero_for_a_perfect_estimate_and_refuses_short_paths() {
    let (gt, _) = synthetic(1000);
    let m = kitti_metric(&gt, &gt).unwrap();
    assert!(m.average.t_err_percent < 1e-10 && m.average.r_err_deg_per_100m < 1e-5, "{:?}", m.average);
    let short: Vec<PoseMatrix> = gt.iter().take(50).copied().collect();
    assert!(kitti_metric(&short, &short).is_err(), "60 m of path has no 100 m segment");
}
