//! `georay report` on a small simulated corridor with its colorized cloud and an evaluation: the
//! report.json numbers against the simulator's own accounts, every figure a PNG of the stated
//! size, trajectory gaps found, and bad inputs named.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use georay::fusion::colorize::{colorize_file, ColorizeOptions};
use georay::geometry::Pose;
use georay::gpu::ResolvedBackend;
use georay::project::Project;
use georay::report::report_dataset::trajectory_quality;
use georay::sim::{generate, SimConfig};
use georay::trajectory::Trajectory;

/// What the shared report run produced.
pub struct ReportRun {
    pub dir: PathBuf,
    pub out: PathBuf,
    pub sim: georay::sim::SimSummary,
    pub points_colored: u64,
    pub stdout: serde_json::Value,
}

/// One simulated corridor, colorized (CPU twin), evaluated, reported through the CLI.
pub fn report_run() -> &'static ReportRun {
    static RUN: OnceLock<ReportRun> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("report_cli");
        if dir.exists() {
            std::fs::remove_dir_all(&dir).unwrap();
        }
        let cfg = SimConfig { length_m: 45.0, kitti_sequence: false, ..Default::default() };
        let sim = generate(&cfg, &dir.join("dataset"), &mut |_| {}).unwrap();
        let project = Project::load(&sim.project).unwrap();
        let colored = dir.join("colored.laz");
        let summary = colorize_file(
            &project,
            &sim.lidar_files[0],
            &colored,
            &ColorizeOptions::default(),
            ResolvedBackend::cpu(),
            &mut |_, _| {},
        )
        .unwrap();
        let gt = dir.join("dataset/ground_truth/trajectory_true.tum");
        let est = dir.join("dataset/trajectory/trajectory.tum");
        let eval = Command::new(env!("CARGO_BIN_EXE_georay"))
            .args(["eval"])
            .arg(&gt)
            .arg(&est)
            .arg("--json")
            .output()
            .unwrap();
        assert!(eval.status.success(), "{}", String::from_utf8_lossy(&eval.stderr));
        std::fs::write(dir.join("eval.json"), &eval.stdout).unwrap();
        let out = dir.join("report");
        let run = Command::new(env!("CARGO_BIN_EXE_georay"))
            .arg("report")
            .arg(&sim.project)
            .arg("--out")
            .arg(&out)
            .arg("--colorized")
            .arg(&colored)
            .arg("--eval")
            .arg(dir.join("eval.json"))
            .arg("--json")
            .output()
            .unwrap();
        assert!(run.status.success(), "georay report: {}", String::from_utf8_lossy(&run.stderr));
        let stdout = serde_json::from_slice(&run.stdout).unwrap();
        ReportRun { dir, out, sim, points_colored: summary.points_colored, stdout }
    })
}

fn report_json(run: &ReportRun) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(run.out.join("report.json")).unwrap()).unwrap()
}

#[test]
fn report_numbers_match_the_simulation() {
    let run = report_run();
    let r = report_json(run);
    let s = &r["projects"][0]["summary"];
    assert_eq!(s["points"].as_u64().unwrap(), run.sim.lidar_points, "LiDAR points");
    assert_eq!(s["images"].as_u64().unwrap(), run.sim.images, "images");
    let duration = s["duration_s"].as_f64().unwrap();
    // The delivered trajectory is sampled at the IMU rate over the whole drive.
    assert!(
        (duration - run.sim.duration_s).abs() <= 1.0 / 200.0 + 1e-9,
        "duration {duration} vs {}",
        run.sim.duration_s
    );
    let truth = georay::trajectory::tum::read_tum(&run.dir.join("dataset/ground_truth/trajectory_true.tum")).unwrap();
    let (a, b) = (truth.poses()[0].translation, truth.poses().last().unwrap().translation);
    let length = s["trajectory_length_m"].as_f64().unwrap();
    // The car drives a gentle curve: the path is a little longer than the chord.
    assert!(length >= a.distance(b) && length < 1.05 * a.distance(b), "length {length} m, chord {} m", a.distance(b));
    let t = &r["projects"][0]["trajectory"];
    assert_eq!(t["gaps"], 0);
    assert!((t["rate_hz"].as_f64().unwrap() - 200.0).abs() < 1e-6, "{}", t["rate_hz"]);
    let c = &r["projects"][0]["calibration"];
    assert_eq!(c["mode"], "check_points", "check_points.json beside the project is used");
    assert_eq!(c["check_points"]["verdict"], "pass");
    assert!(c["gallery"].as_array().unwrap().len() >= 4);
    let col = &r["colorization"];
    assert_eq!(col["points_colored"].as_u64().unwrap(), run.points_colored, "colorize's own count");
    assert_eq!(col["points"].as_u64().unwrap(), run.sim.lidar_points);
    let per_image: u64 = col["per_image"].as_array().unwrap().iter().map(|i| i["points"].as_u64().unwrap()).sum();
    assert_eq!(per_image, run.points_colored, "per-image counts add up");
    assert!(r["evaluation"]["summaries"][0]["ape"].is_object());
    assert_eq!(run.stdout["qc_verdict"], "pass");
}

/// Every `{"file", "caption", "width_px", "height_px"}` object under `value`.
pub fn figures(value: &serde_json::Value, out: &mut Vec<serde_json::Value>) {
    match value {
        serde_json::Value::Object(map) => {
            if map.contains_key("caption") && map.contains_key("file") {
                out.push(value.clone());
            }
            map.values().for_each(|v| figures(v, out));
        }
        serde_json::Value::Array(list) => list.iter().for_each(|v| figures(v, out)),
        _ => {}
    }
}

#[test]
fn every_figure_is_a_png_of_its_stated_size_with_numbers_in_its_caption() {
    let run = report_run();
    let mut list = Vec::new();
    figures(&report_json(run), &mut list);
    // top view, density, speed, attitude, 3 cameras, gallery, colorized view.
    assert!(list.len() >= 10, "{} figures", list.len());
    assert_eq!(run.stdout["figures"].as_u64().unwrap() as usize, list.len());
    for f in &list {
        let path = run.out.join(f["file"].as_str().unwrap());
        let img = image::open(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert_eq!(
            (img.width() as u64, img.height() as u64),
            (f["width_px"].as_u64().unwrap(), f["height_px"].as_u64().unwrap()),
            "{}",
            path.display()
        );
        let caption = f["caption"].as_str().unwrap();
        assert!(caption.chars().any(|c| c.is_ascii_digit()), "caption without a number: {caption}");
    }
    let html = std::fs::read_to_string(run.out.join("index.html")).unwrap();
    for banned in ["<script", "http://", "https://"] {
        assert!(!html.contains(banned), "index.html must be self-contained, found {banned}");
    }
}

#[test]
fn trajectory_gaps_are_found() {
    // 10 Hz poses with a 1.5 s hole after t = 2 s.
    let times: Vec<f64> = (0..50).map(|k| f64::from(k) * 0.1).filter(|t| !(2.05..3.5).contains(t)).collect();
    let poses = times.iter().map(|&t| Pose::new(glam::DQuat::IDENTITY, glam::DVec3::new(2.0 * t, 0.0, 0.0))).collect();
    let trajectory = Trajectory::new(times, poses).unwrap();
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("figures")).unwrap();
    let (q, figs) = trajectory_quality(&trajectory, dir.path(), "t").unwrap();
    assert_eq!(q.gaps, 1, "{q:?}");
    assert!((q.largest_gap_s - 1.5).abs() < 1e-9 && (q.gap_list[0].start_s - 2.0).abs() < 1e-9, "{q:?}");
    assert!((q.mean_speed_mps - 2.0).abs() < 1e-9 && (q.max_speed_mps - 2.0).abs() < 1e-9, "{q:?}");
    assert_eq!(figs.len(), 2);
}

#[test]
fn bad_report_inputs_are_named() {
    let run = report_run();
    let out = run.dir.join("bad_report");
    let not_eval = run.dir.join("not_eval.json");
    std::fs::write(&not_eval, "{\"hello\": 1}").unwrap();
    let missing = run.dir.join("missing.json");
    let cases: [(&[&str], &str); 3] = [
        (&["--eval", not_eval.to_str().unwrap()], "not `georay eval --json` output"),
        (&["--colorized", run.sim.lidar_files[0].to_str().unwrap()], "not a georay colorize output"),
        (&["--check-points", missing.to_str().unwrap()], "missing.json"),
    ];
    for (extra, what) in cases {
        let o = Command::new(env!("CARGO_BIN_EXE_georay"))
            .arg("report")
            .arg(&run.sim.project)
            .arg("--out")
            .arg(&out)
            .args(extra)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && stderr.contains(what), "{extra:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
}
