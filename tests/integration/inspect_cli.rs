//! The real `georay` binary: `inspect` on real files of every kind (text and `--json`), `inspect`
//! on bad input (non-zero exit, the file named, no panic) and `gpu-info --json`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

use crate::common::shared_data;

fn georay(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_georay")).args(args).output().expect("the georay binary runs")
}

fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// `georay inspect FILE --json`, which must succeed, as JSON.
fn inspect_json(path: &Path) -> Value {
    let out = georay(&["inspect", path.to_str().unwrap(), "--json"]);
    assert!(out.status.success(), "inspect {} failed: {}", path.display(), stderr(&out));
    serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("inspect --json of {} is not JSON ({e}): {}", path.display(), stdout(&out)))
}

/// `georay inspect FILE` (text), which must succeed and print `format  <expected...>`.
fn assert_text_format(path: &Path, format_starts_with: &str) {
    let out = georay(&["inspect", path.to_str().unwrap()]);
    assert!(out.status.success(), "inspect {} failed: {}", path.display(), stderr(&out));
    let text = stdout(&out);
    let format_line =
        text.lines().find(|l| l.starts_with("format")).unwrap_or_else(|| panic!("no format line: {text}"));
    assert!(
        format_line["format".len()..].trim_start().starts_with(format_starts_with),
        "expected format '{format_starts_with}...', got '{format_line}'"
    );
}

/// Runs `inspect` on a bad file: it must fail cleanly, naming the file.
fn assert_inspect_fails_cleanly(path: &Path) {
    let out = georay(&["inspect", path.to_str().unwrap()]);
    let err = stderr(&out);
    assert!(!out.status.success(), "inspect {} succeeded on bad input: {}", path.display(), stdout(&out));
    assert!(!err.contains("panicked"), "inspect {} panicked: {err}", path.display());
    let name = path.file_name().unwrap().to_str().unwrap();
    assert!(err.contains(name), "stderr does not name {name}: {err}");
}

#[test]
fn inspect_laz_json_reports_110000_points_and_text_prints_the_format() {
    let Some(dir) = shared_data("pdal_las_sbet_samples") else { return };
    for name in ["autzen_trim.laz", "autzen_trim.las"] {
        let path = dir.join("las").join(name);
        let v = inspect_json(&path);
        assert_eq!(v["facts"]["point_count"], 110_000, "{name}: {v}");
        assert_eq!(v["facts"]["las_point_format"], 3, "{name}");
        assert_eq!(v["facts"]["point_record_checks"][0], "ok", "{name}: {v}");
        let expected = if name.ends_with(".laz") { "LAZ 1.2 (point format 3)" } else { "LAS 1.2 (point format 3)" };
        assert_eq!(v["format"], expected);
        assert_text_format(&path, expected);
    }
}

#[test]
fn inspect_sbet_json_reports_two_poses() {
    let Some(dir) = shared_data("pdal_las_sbet_samples") else { return };
    let path = dir.join("sbet/2-points.sbet");
    let v = inspect_json(&path);
    assert_eq!(v["format"], "Applanix SBET");
    assert_eq!(v["facts"]["poses"], 2, "{v}");
    // SOURCE.md: t = 151631.00284 / 151631.00783 s (seconds of week).
    let t0 = v["facts"]["time_start_s"].as_f64().unwrap();
    assert!((t0 - 151_631.002_84).abs() < 1e-4, "time_start_s {t0}");
    assert_text_format(&path, "Applanix SBET");
}

/// Number of distinct timestamps among the data lines of a TUM file (the reader keeps the later pose
/// of a repeated timestamp).
fn distinct_tum_timestamps(path: &Path) -> usize {
    let text = std::fs::read_to_string(path).unwrap();
    let mut stamps: Vec<&str> = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .map(|l| l.split_whitespace().next().unwrap())
        .collect();
    stamps.sort_unstable();
    stamps.dedup();
    stamps.len()
}

#[test]
fn inspect_tum_json_reports_the_pose_count() {
    let Some(dir) = shared_data("evo_test_trajectories") else { return };
    for name in ["fr2_desk_groundtruth.txt", "freiburg1_xyz-groundtruth.txt"] {
        let path = dir.join(name);
        let v = inspect_json(&path);
        assert_eq!(v["format"], "TUM trajectory", "{name}");
        let expected = distinct_tum_timestamps(&path);
        assert_eq!(v["facts"]["poses"].as_u64(), Some(expected as u64), "{name}: {v}");
        assert_text_format(&path, "TUM trajectory");
    }
}

#[test]
fn inspect_kitti_bin_png_and_calib() {
    let Some(dir) = shared_data("kitti_object_3frames") else { return };
    // SOURCE.md: 115384 points in 000000.bin; PNG 1224x370; P2 fx = 707.0493.
    let bin = dir.join("velodyne/000000.bin");
    let v = inspect_json(&bin);
    assert_eq!(v["format"], "KITTI Velodyne .bin");
    assert_eq!(v["facts"]["point_count"], 115_384, "{v}");
    assert_eq!(v["facts"]["point_count"].as_u64().unwrap() * 16, std::fs::metadata(&bin).unwrap().len());
    assert_text_format(&bin, "KITTI Velodyne .bin");

    let png = dir.join("image_2/000000.png");
    let v = inspect_json(&png);
    assert_eq!((v["facts"]["width_px"].as_u64(), v["facts"]["height_px"].as_u64()), (Some(1224), Some(370)), "{v}");
    assert_text_format(&png, "Png image");

    let calib = dir.join("calib/000000.txt");
    let v = inspect_json(&calib);
    assert_eq!(v["format"], "KITTI calibration");
    assert_eq!(v["facts"]["kind"], "Object");
    assert_eq!(v["facts"]["p2_intrinsics_px"]["fx"], 707.0493, "{v}");
    assert_text_format(&calib, "KITTI calibration");
}

#[test]
fn inspect_several_files_json_is_an_array_in_order() {
    let Some(dir) = shared_data("kitti_object_3frames") else { return };
    let files: Vec<PathBuf> =
        ["velodyne/000001.bin", "image_2/000001.png", "calib/000001.txt"].iter().map(|f| dir.join(f)).collect();
    let mut args = vec!["inspect", "--json"];
    args.extend(files.iter().map(|f| f.to_str().unwrap()));
    let out = georay(&args);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let formats: Vec<&str> = v.as_array().unwrap().iter().map(|s| s["format"].as_str().unwrap()).collect();
    assert_eq!(formats, ["KITTI Velodyne .bin", "Png image", "KITTI calibration"]);
    assert_eq!(v[0]["facts"]["point_count"], 120_268);
}

#[test]
fn inspect_bad_input_exits_non_zero_and_names_the_file() {
    let tmp = tempfile::tempdir().unwrap();
    assert_inspect_fails_cleanly(&tmp.path().join("does_not_exist.las"));

    let text = tmp.path().join("not_a_cloud.laz");
    std::fs::write(&text, "x y z\n1 2 3\n").unwrap();
    assert_inspect_fails_cleanly(&text);

    let empty = tmp.path().join("empty_scan.bin");
    std::fs::write(&empty, [0u8; 10]).unwrap();
    assert_inspect_fails_cleanly(&empty);

    let unknown = tmp.path().join("mystery.xyz123");
    std::fs::write(&unknown, "1 2 3\n").unwrap();
    assert_inspect_fails_cleanly(&unknown);

    let Some(dir) = shared_data("pdal_las_sbet_samples") else { return };
    let full = std::fs::read(dir.join("las/autzen_trim.las")).unwrap();
    // Cut inside the header, inside the VLRs/first records, and mid-way through the records.
    for (i, len) in [100, 5_000, full.len() / 2].into_iter().enumerate() {
        let cut = tmp.path().join(format!("truncated_{i}.las"));
        std::fs::write(&cut, &full[..len]).unwrap();
        assert_inspect_fails_cleanly(&cut);
    }
    let full_laz = std::fs::read(dir.join("las/autzen_trim.laz")).unwrap();
    let cut = tmp.path().join("truncated.laz");
    std::fs::write(&cut, &full_laz[..full_laz.len() / 2]).unwrap();
    assert_inspect_fails_cleanly(&cut);

    // One bad file among good ones still fails the command, naming the bad one.
    let out = georay(&["inspect", dir.join("las/simple.las").to_str().unwrap(), text.to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("not_a_cloud.laz"), "{}", stderr(&out));
}

#[test]
fn gpu_info_json_reports_an_adapter() {
    let out = georay(&["gpu-info", "--json"]);
    assert!(out.status.success(), "gpu-info failed (a wgpu adapter is required): {}", stderr(&out));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("not JSON ({e}): {}", stdout(&out)));
    assert!(!v["adapter"]["name"].as_str().unwrap().is_empty(), "{v}");
    assert!(v["adapter"]["max_storage_buffer_binding_size"].as_u64().unwrap() > 0, "{v}");
    let auto = v["auto_backend"].as_str().unwrap();
    assert!(auto == "gpu" || auto == "cpu", "{v}");
    assert_eq!(auto == "cpu", v["adapter"]["device_type"] == "Cpu", "{v}");
}
