//! QC snapshots and the `georay qc` report through the CLI on a small simulated corridor: the
//! marks sit on the reported pixels, the 3D view shows points and its label, QC numbers react to
//! a boresight error.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use georay::sim::{generate, SimConfig};

/// Marks must cover a pixel this close to the reported one.
const MARK_TOLERANCE_PX: i64 = 2;
/// A point the corridor's cameras see several times (on the centre line, 12 m in).
const POINT: &str = "--point=12,0.2,0";

fn dataset(name: &str, boresight_error_deg: f64) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("qc_snapshots").join(name);
    if dir.exists() {
        std::fs::remove_dir_all(&dir).unwrap();
    }
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = SimConfig {
        length_m: 40.0,
        image_size_px: [320, 200],
        kitti_sequence: false,
        camera_boresight_error_deg: boresight_error_deg,
        ..Default::default()
    };
    generate(&cfg, &dir, &mut |_| {}).unwrap().project
}

fn clean() -> &'static Path {
    static P: OnceLock<PathBuf> = OnceLock::new();
    P.get_or_init(|| dataset("clean", 0.0))
}

fn georay(args: &[&str]) -> serde_json::Value {
    let out = Command::new(env!("CARGO_BIN_EXE_georay")).args(args).output().unwrap();
    assert!(out.status.success(), "georay {args:?}: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&out.stdout)))
}

fn out_dir(name: &str) -> PathBuf {
    let dir = clean().parent().unwrap().join(name);
    if dir.exists() {
        std::fs::remove_dir_all(&dir).unwrap();
    }
    dir
}

/// Whether some pixel within MARK_TOLERANCE_PX of the OpenCV pixel `at` passes `is_mark`.
fn marked_near(path: &Path, at: &serde_json::Value, is_mark: impl Fn([u8; 3]) -> bool) -> bool {
    let img = image::open(path).unwrap().to_rgb8();
    let (u, v) = (at[0].as_f64().unwrap().round() as i64, at[1].as_f64().unwrap().round() as i64);
    (-MARK_TOLERANCE_PX..=MARK_TOLERANCE_PX).any(|dy| {
        (-MARK_TOLERANCE_PX..=MARK_TOLERANCE_PX).any(|dx| {
            let (x, y) = (u + dx, v + dy);
            x >= 0
                && y >= 0
                && (x as u32) < img.width()
                && (y as u32) < img.height()
                && is_mark(img.get_pixel(x as u32, y as u32).0)
        })
    })
}

fn magenta(p: [u8; 3]) -> bool {
    p == [255, 0, 255]
}

#[test]
fn snapshot_backproject_closest_marked_magenta_within_2px_and_strip_of_following_images() {
    let project = clean().to_str().unwrap().to_string();
    let dir = out_dir("bp_snap");
    let json = georay(&["backproject", &project, POINT, "--json", "--snapshot", dir.to_str().unwrap()]);
    let hits = json["hits"].as_array().unwrap();
    assert!(hits.len() >= 2, "{json}");
    let snap = &json["snapshots"];
    let closest = Path::new(snap["closest_png"].as_str().unwrap());
    assert!(marked_near(closest, &hits[0]["pixel"], magenta), "no magenta within 2 px of {}", hits[0]["pixel"]);
    let other = snap["other_images"].as_array().unwrap();
    assert_eq!(other.len(), hits.len() - 1, "{snap}");
    assert!(dir.join("snapshots.json").is_file());
    let strip_images = snap["strip_images"].as_array().unwrap();
    if strip_images.len() > 1 {
        let strip = image::open(dir.join("strip.png")).unwrap().to_rgb8();
        let first = image::open(closest).unwrap();
        let scale = snap["strip_scale"].as_f64().unwrap();
        let tile_w = (f64::from(first.width()) * scale).round() as u32;
        assert!(strip.width() >= tile_w * strip_images.len() as u32, "strip {} px wide", strip.width());
        assert!(strip.height() < first.height(), "tiles are scaled down");
        assert!(strip.pixels().filter(|p| magenta(p.0)).count() >= 4 * strip_images.len(), "marks in the strip");
    }
}

#[test]
fn snapshot_intersect_measurements_red_and_3d_view_has_points_and_label_ink() {
    let project = clean().to_str().unwrap().to_string();
    let bp = georay(&["backproject", &project, POINT, "--json"]);
    let obs = crate::common::obs_args_from_hits(bp["hits"].as_array().unwrap());
    let dir = out_dir("ix_snap");
    let mut args = vec!["intersect", &project, "--json", "--snapshot", dir.to_str().unwrap()];
    args.extend(obs.iter().map(String::as_str));
    let json = georay(&args);
    let images = json["snapshots"]["images"].as_array().unwrap();
    assert_eq!(images.len(), obs.len());
    for snap in images {
        let png = Path::new(snap["png"].as_str().unwrap());
        assert!(marked_near(png, &snap["pixel_measured"], |p| p == [255, 0, 0]), "red mark in {}", png.display());
    }
    // The default backend (auto) draws with any adapter, lavapipe included: a skipped view fails.
    let view = json["snapshots"]["view_3d"]
        .as_str()
        .unwrap_or_else(|| panic!("3D view skipped: {}", json["snapshots"]["view_3d_skipped"]));
    let img = image::open(view).unwrap().to_rgb8();
    let drawn = img.pixels().filter(|p| p.0 != [20, 22, 28]).count();
    assert!(drawn * 5 > img.pixels().len(), "only {drawn} non-background pixels in the 3D view");
    let b = json["snapshots"]["view_3d_label_box"].as_array().unwrap();
    let (x0, y0, w, h) =
        (b[0].as_i64().unwrap(), b[1].as_i64().unwrap(), b[2].as_i64().unwrap(), b[3].as_i64().unwrap());
    let ink = (y0.max(0)..y0 + h)
        .flat_map(|y| (x0.max(0)..x0 + w).map(move |x| (x as u32, y as u32)))
        .filter(|&(x, y)| x < img.width() && y < img.height())
        .filter(|&(x, y)| {
            let p = img.get_pixel(x, y).0;
            p[0] > 200 && p[1] < 90 && p[2] > 200
        })
        .count();
    assert!(ink >= 20, "label ink: {ink} magenta pixels in the label box {b:?}");
    assert!(marked_near(Path::new(view), &json["snapshots"]["view_3d_solution_px"], magenta), "solution marker");
}

#[test]
fn snapshot_intersect_backend_cpu_skips_3d_view_and_says_so() {
    let project = clean().to_str().unwrap().to_string();
    let bp = georay(&["backproject", &project, POINT, "--json"]);
    let h = &bp["hits"];
    let obs = |i: usize| {
        format!(
            "--obs={}/{}:{},{}",
            h[i]["camera"].as_str().unwrap(),
            h[i]["image"].as_str().unwrap(),
            h[i]["pixel"][0],
            h[i]["pixel"][1]
        )
    };
    let dir = out_dir("ix_cpu");
    let json = georay(&[
        "intersect",
        &project,
        &obs(0),
        &obs(1),
        "--json",
        "--backend",
        "cpu",
        "--snapshot",
        dir.to_str().unwrap(),
    ]);
    assert!(json["snapshots"]["view_3d"].is_null(), "{json}");
    assert!(json["snapshots"]["view_3d_skipped"].as_str().unwrap().contains("GPU"));
    assert!(!dir.join("solution_3d.png").exists());
}

#[test]
fn qc_cli_half_degree_boresight_error_clearly_above_none_and_writes_camera_pngs() {
    let run = |project: &Path, name: &str| {
        let out = project.parent().unwrap().join(name);
        let json = georay(&["qc", project.to_str().unwrap(), "--out", out.to_str().unwrap(), "--json"]);
        (json, out)
    };
    let (good, good_dir) = run(clean(), "qc_out");
    let (bad, bad_dir) = run(&dataset("boresight", 0.5), "qc_out");
    let mean = |j: &serde_json::Value| j["report"]["mean_error_px"].as_f64().unwrap();
    eprintln!("QC mean: {:.2e} px without, {:.3} px with a 0.5 deg boresight error", mean(&good), mean(&bad));
    assert!(mean(&good) < 0.01, "{}", good["report"]);
    assert!(mean(&bad) > 0.1 && mean(&bad) > 20.0 * mean(&good), "{}", bad["report"]);
    let first = &bad["report"]["cameras"][0];
    assert!(first["mean_error_px"].as_f64().unwrap() > 0.3, "the first camera carries the error: {first}");
    for dir in [&good_dir, &bad_dir] {
        let report: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
        assert!(report["observations"].as_u64().unwrap() >= 50);
    }
    let pngs = bad["pngs"].as_array().unwrap();
    assert!(pngs.len() >= 3, "{bad}");
    for png in pngs {
        let img = image::open(png.as_str().unwrap()).unwrap().to_rgb8();
        let mut colors: Vec<[u8; 3]> = img.pixels().step_by(7).map(|p| p.0).collect();
        colors.sort_unstable();
        colors.dedup();
        assert!(img.width() >= 640 && colors.len() > 200, "{png}: {} colours", colors.len());
        assert!(img.pixels().any(|p| p.0 == [255, 0, 255]), "{png}: magenta marks");
    }
}
