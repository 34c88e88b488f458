//! QC on real data (measured check points, no truth): the simulator's check_points.json against
//! its exact truth, residual statistics and verdicts that react to a boresight error, JSON and CSV
//! agreeing, the CLI never reading ground_truth/, and bad check-point files.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use georay::fusion::check_point_file::{read_check_point_file, CSV_HEADER};
use georay::fusion::image_catalog::ImageCatalog;
use georay::fusion::qc::{read_true_calibration, with_camera_mountings};
use georay::fusion::qc_observed::{observed_qc, ObservedQcOptions};
use georay::fusion::sensors::project_trajectory;
use georay::project::Project;
use georay::sim::check_points::PIXEL_SIGMA_PX;
use georay::sim::{generate, SimConfig};
use georay::trajectory::{read_trajectory, ReadOptions, TrajectoryFormat};

/// Measured minus true pixel stays within this many sigma (per axis, over a few hundred samples).
const NOISE_BOUND_SIGMA: f64 = 5.0;
/// RMS of a 2D residual with per-axis sigma s is s * sqrt(2); the sample RMS stays within 25 %.
const RMS_RELATIVE_TOLERANCE: f64 = 0.25;

fn dataset(name: &str, boresight_error_deg: f64) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("qc_check_points").join(name);
    if dir.exists() {
        std::fs::remove_dir_all(&dir).unwrap();
    }
    let cfg = SimConfig {
        length_m: 45.0,
        kitti_sequence: false,
        camera_boresight_error_deg: boresight_error_deg,
        ..Default::default()
    };
    generate(&cfg, &dir, &mut |_| {}).unwrap();
    dir
}

fn clean() -> &'static Path {
    static P: OnceLock<PathBuf> = OnceLock::new();
    P.get_or_init(|| dataset("clean", 0.0))
}

fn tilted() -> &'static Path {
    static P: OnceLock<PathBuf> = OnceLock::new();
    P.get_or_init(|| dataset("tilted", 1.0))
}

fn catalog(dir: &Path) -> ImageCatalog {
    let project = Project::load(&dir.join("project.toml")).unwrap();
    ImageCatalog::from_project(&project, &project_trajectory(&project).unwrap()).unwrap()
}

#[test]
fn simulated_pixels_are_the_true_projection_plus_the_stated_noise() {
    let dir = clean();
    let file = read_check_point_file(&dir.join("check_points.json")).unwrap();
    assert!(file.has_observations && file.points.len() > 20, "{} points", file.points.len());
    // The truth, through the library's catalogue: true calibration and true trajectory.
    let project = Project::load(&dir.join("project.toml")).unwrap();
    let gt = dir.join("ground_truth");
    let true_project =
        with_camera_mountings(&project, &read_true_calibration(&gt.join("calibration_true.json")).unwrap()).unwrap();
    let true_trajectory =
        read_trajectory(&gt.join("trajectory_true.tum"), TrajectoryFormat::Tum, &ReadOptions::default()).unwrap();
    let truth = ImageCatalog::from_project(&true_project, &true_trajectory).unwrap();
    let (mut n, mut sum_sq) = (0usize, 0.0);
    for p in &file.points {
        assert_eq!(p.point_in_world.z, 0.0, "{}: lane corners lie on the road", p.name);
        for o in &p.observations {
            let image = &truth.images[truth.find(&o.camera, &o.image).unwrap()];
            let camera = &truth.cameras[image.camera_index].camera;
            let true_px = camera.project(image.camera_from_world.transform_point(p.point_in_world)).unwrap().pixel;
            let d = o.pixel - true_px;
            let bound = NOISE_BOUND_SIGMA * PIXEL_SIGMA_PX;
            assert!(
                d.x.abs() < bound && d.y.abs() < bound,
                "{} in {}/{}: {d} px from truth",
                p.name,
                o.camera,
                o.image
            );
            sum_sq += d.length_squared();
            n += 1;
        }
    }
    let rms = (sum_sq / n as f64).sqrt();
    let expected = PIXEL_SIGMA_PX * 2f64.sqrt();
    assert!((rms / expected - 1.0).abs() < RMS_RELATIVE_TOLERANCE, "noise RMS {rms} px over {n}, expected {expected}");
}

#[test]
fn correct_calibration_passes_with_residuals_at_the_noise_level() {
    let dir = clean();
    let file = read_check_point_file(&dir.join("check_points.json")).unwrap();
    let report = observed_qc(&file, &catalog(dir), &ObservedQcOptions::default()).unwrap();
    assert!(report.passed, "checks: {:#?}", report.checks);
    let expected = PIXEL_SIGMA_PX * 2f64.sqrt();
    for c in &report.cameras {
        // Only the trajectory's 200 Hz interpolation adds to the measurement noise.
        assert!(
            (c.stats.rms_px / expected - 1.0).abs() < 0.35,
            "{}: RMS {} px, noise {expected}",
            c.camera,
            c.stats.rms_px
        );
        assert!(c.stats.mean_px <= c.stats.rms_px && c.stats.rms_px <= c.stats.max_px, "{:?}", c.stats);
    }
    let per_image: usize = report.images.iter().map(|i| i.stats.observations).sum();
    assert_eq!(per_image, report.observations, "every observation is in one image's statistics");
    assert!(report.points_well_determined >= 5, "{} well-determined points", report.points_well_determined);
    for p in report.points.iter().filter(|p| !p.weak_geometry) {
        let (e, s) = (p.error_norm_m.unwrap(), p.std_dev_m.unwrap());
        // The error of a well-determined point is consistent with its covariance (5 sigma).
        assert!(e < 5.0 * s.length().max(1e-3), "{}: error {e} m vs std {s} m", p.point);
        let cov = p.covariance_m2.unwrap();
        assert!((cov[0][1] - cov[1][0]).abs() < 1e-12 && cov[2][2] > 0.0, "{}: covariance {cov:?}", p.point);
    }
    let single: Vec<_> = report.points.iter().filter(|p| p.observations == 1).collect();
    for p in &single {
        assert!(p.intersected_in_world.is_none() && p.not_intersected.is_some(), "{p:?}");
    }
}

#[test]
fn boresight_error_fails_only_the_tilted_camera() {
    let dir = tilted();
    let file = read_check_point_file(&dir.join("check_points.json")).unwrap();
    let report = observed_qc(&file, &catalog(dir), &ObservedQcOptions::default()).unwrap();
    assert!(!report.passed && report.verdict == "fail");
    for check in report.checks.iter().filter(|c| c.name.starts_with("camera ")) {
        let tilted_camera = check.name.contains("front_left");
        assert_eq!(check.passed, !tilted_camera, "{check:?}");
    }
    let front = report.cameras.iter().find(|c| c.camera == "front_left").unwrap();
    let rear = report.cameras.iter().find(|c| c.camera == "rear").unwrap();
    assert!(front.stats.rms_px > 3.0 * rear.stats.rms_px, "front_left {:?} vs rear {:?}", front.stats, rear.stats);
}

fn georay(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_georay")).args(args).output().unwrap()
}

fn json_to_csv(json: &Path, csv: &Path) {
    let file = read_check_point_file(json).unwrap();
    let mut text = format!("{CSV_HEADER}\n");
    for p in &file.points {
        let [x, y, z] = p.point_in_world.to_array();
        for o in &p.observations {
            text.push_str(&format!(
                "{},{x:?},{y:?},{z:?},{},{},{:?},{:?}\n",
                p.name, o.camera, o.image, o.pixel.x, o.pixel.y
            ));
        }
    }
    std::fs::write(csv, text).unwrap();
}

#[test]
fn cli_reads_json_and_csv_alike_without_ground_truth() {
    // A copy of the dataset without ground_truth/: QC on check points never needs it.
    let src = clean();
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("qc_check_points").join("no_truth");
    if dir.exists() {
        std::fs::remove_dir_all(&dir).unwrap();
    }
    let status = Command::new("cp").arg("-a").arg(src).arg(&dir).status().unwrap();
    assert!(status.success());
    std::fs::remove_dir_all(dir.join("ground_truth")).unwrap();
    let project = dir.join("project.toml").display().to_string();
    // The project file names absolute paths of the source dataset; point it at the copy.
    let text = std::fs::read_to_string(&project).unwrap().replace(src.to_str().unwrap(), dir.to_str().unwrap());
    std::fs::write(&project, text).unwrap();
    let json = dir.join("check_points.json");
    let csv = dir.join("check_points.csv");
    json_to_csv(&json, &csv);
    let mut reports = Vec::new();
    for (file, out) in [(&json, "qc_json"), (&csv, "qc_csv")] {
        let out_dir = dir.join(out);
        let run = georay(&[
            "qc",
            &project,
            "--check-points",
            file.to_str().unwrap(),
            "--out",
            out_dir.to_str().unwrap(),
            "--json",
        ]);
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
        let v: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
        assert_eq!(v["report"]["verdict"], "pass");
        assert!(out_dir.join("qc_front_left.png").is_file());
        reports.push(v["report"].clone());
    }
    for key in ["overall", "cameras", "images", "checks", "outliers"] {
        assert_eq!(reports[0][key], reports[1][key], "{key}: JSON and CSV disagree");
    }
}

fn bad_file(name: &str, text: &str) -> (PathBuf, std::process::Output) {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("qc_check_points").join("bad");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    let project = clean().join("project.toml");
    let out = dir.join(format!("{name}_out"));
    let run = georay(&[
        "qc",
        project.to_str().unwrap(),
        "--check-points",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    (path, run)
}

#[test]
fn bad_check_point_files_are_named_errors() {
    let cases = [
        ("unknown.csv", format!("{CSV_HEADER}\nP1,12,0.2,0,front_left,000001.png,100,100\nP1,12,0.2,0,front_left,999999.png,10,10\n"), "line 3", "no such image"),
        ("unknown_camera.csv", format!("{CSV_HEADER}\nP1,12,0.2,0,side,000001.png,100,100\n"), "line 2", "no such image"),
        ("outside.csv", format!("{CSV_HEADER}\nP1,12,0.2,0,front_left,000001.png,700,100\n"), "line 2", "outside the 640x400 image"),
        ("outside.json", r#"{"check_points": [{"name": "P1", "point_in_world": [12, 0.2, 0], "observations": [{"camera": "rear", "image": "000001.png", "pixel": [-3, 10]}]}]}"#.to_string(), "P1", "outside the 640x400 image"),
    ];
    for (name, text, place, what) in cases {
        let (path, run) = bad_file(name, &text);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(3), "{name}: {stderr}");
        assert!(
            stderr.contains(path.to_str().unwrap()) && stderr.contains(place) && stderr.contains(what),
            "{name}: {stderr}"
        );
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
}

#[test]
fn a_point_with_one_observation_is_reported_not_intersected() {
    let file = read_check_point_file(&clean().join("check_points.json")).unwrap();
    let seen_twice = file.points.iter().find(|p| p.observations.len() >= 2).unwrap();
    let o = &seen_twice.observations[0];
    let [x, y, z] = seen_twice.point_in_world.to_array();
    let text = format!("{CSV_HEADER}\nONE,{x},{y},{z},{},{},{},{}\n", o.camera, o.image, o.pixel.x, o.pixel.y);
    let (_, run) = bad_file("single.csv", &text);
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    assert!(stdout.contains("point ONE: not intersected (1 observation(s)"), "{stdout}");
}
