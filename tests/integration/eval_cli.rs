//! The real `georay eval` binary: JSON and table output, several estimates, the aligned estimate
//! written in the input's format, PNG plots, and bad input (no overlap, too few poses, NaN,
//! time going back, index-only KITTI mixed with timed, unequal KITTI counts).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use glam::DQuat;
use serde_json::Value;

use crate::common::shared_data;
use crate::eval_four_dof::drive;

fn georay(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_georay")).args(args).output().expect("the georay binary runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// A TUM file of the synthetic drive, times shifted by `dt`, positions offset by `dx` metres in x.
fn write_tum(path: &Path, n: usize, dt: f64, dx: f64) {
    let (times, poses) = drive(n);
    let mut out = String::new();
    for (t, p) in times.iter().zip(&poses) {
        let q = DQuat::from_mat3(&p.rotation);
        let v = p.translation;
        writeln!(out, "{} {} {} {} {} {} {} {}", t + dt, v.x + dx, v.y, v.z, q.x, q.y, q.z, q.w).unwrap();
    }
    std::fs::write(path, out).unwrap();
}

fn path_str(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn json_of(out: &Output) -> Value {
    assert!(out.status.success(), "georay eval failed: {}", text(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("not JSON ({e}): {}", text(&out.stdout)))
}

/// Runs `georay eval ARGS` on bad input: it must fail without panicking and name `file` and `what`.
fn assert_fails(args: &[&str], file: &Path, what: &str) {
    let out = georay(args);
    let err = text(&out.stderr);
    assert!(!out.status.success(), "eval succeeded on bad input {args:?}: {}", text(&out.stdout));
    assert!(!err.contains("panicked"), "eval panicked: {err}");
    let name = file.file_name().unwrap().to_str().unwrap();
    assert!(err.contains(name), "stderr does not name {name}: {err}");
    assert!(err.contains(what), "stderr does not say '{what}': {err}");
}

#[test]
fn eval_cli_json_table_aligned_output_and_plots() {
    let dir = tempfile::tempdir().unwrap();
    let (gt, est, est2) = (dir.path().join("gt.txt"), dir.path().join("est.txt"), dir.path().join("est2.txt"));
    write_tum(&gt, 600, 0.0, 0.0);
    write_tum(&est, 600, 0.003, 2.5);
    write_tum(&est2, 400, -0.004, -1.0);
    // No alignment: every position is 2.5 m off in x.
    let v = json_of(&georay(&["eval", path_str(&gt), path_str(&est), "--json"]));
    assert_eq!(v["pairs"], 600);
    assert!((v["ape"]["stats"]["rmse"].as_f64().unwrap() - 2.5).abs() < 1e-9, "{}", v["ape"]);
    assert!((v["ape"]["per_axis_m"][0]["mae"].as_f64().unwrap() - 2.5).abs() < 1e-9);
    // SE(3) removes the offset; the alignment translation is the offset back.
    let aligned = dir.path().join("aligned.txt");
    let plots = dir.path().join("plots");
    let v = json_of(&georay(&[
        "eval",
        path_str(&gt),
        path_str(&est),
        "--align",
        "se3",
        "--json",
        "--aligned-out",
        path_str(&aligned),
        "--plots",
        path_str(&plots),
        "--kitti-metric",
    ]));
    assert!(v["ape"]["stats"]["rmse"].as_f64().unwrap() < 1e-6, "{}", v["ape"]);
    assert!((v["alignment"]["translation_m"][0].as_f64().unwrap() + 2.5).abs() < 1e-6, "{}", v["alignment"]);
    assert!(v["kitti"]["average"]["t_err_percent"].as_f64().unwrap() < 1e-6);
    // The written estimate is TUM again and matches the ground truth with no alignment.
    let again = json_of(&georay(&["eval", path_str(&gt), path_str(&aligned), "--json"]));
    assert!(again["ape"]["stats"]["rmse"].as_f64().unwrap() < 1e-6, "{}", again["ape"]);
    let mut pngs: Vec<PathBuf> = std::fs::read_dir(&plots).unwrap().map(|e| e.unwrap().path()).collect();
    pngs.sort();
    assert!(pngs.len() >= 6, "plots: {pngs:?}");
    for p in &pngs {
        let bytes = std::fs::read(p).unwrap();
        assert!(bytes.starts_with(b"\x89PNG") && bytes.len() > 5000, "{} is not a drawn PNG", p.display());
    }
    // Two estimates: a table with a row each, and a JSON array.
    let out = georay(&["eval", path_str(&gt), path_str(&est), path_str(&est2), "--align", "4dof"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let table = text(&out.stdout);
    assert!(
        table.lines().any(|l| l.starts_with("est.txt ")) && table.lines().any(|l| l.starts_with("est2.txt ")),
        "{table}"
    );
    let v = json_of(&georay(&["eval", path_str(&gt), path_str(&est), path_str(&est2), "--json"]));
    assert_eq!(v.as_array().unwrap().len(), 2);
    assert_eq!(v[1]["pairs"], 400);
}

#[test]
fn eval_cli_rejects_bad_input_naming_the_file_and_record() {
    let dir = tempfile::tempdir().unwrap();
    let gt = dir.path().join("gt.txt");
    write_tum(&gt, 200, 0.0, 0.0);
    let far = dir.path().join("far_in_time.txt");
    write_tum(&far, 200, 5000.0, 0.0);
    assert_fails(&["eval", path_str(&gt), path_str(&far)], &far, "no pose time within");

    let two = dir.path().join("two_poses.txt");
    write_tum(&two, 2, 0.0, 0.0);
    assert_fails(&["eval", path_str(&gt), path_str(&two), "--align", "se3"], &two, "at least 3 associated poses");

    let lines: Vec<String> = std::fs::read_to_string(&gt).unwrap().lines().map(String::from).collect();
    let nan = dir.path().join("nan_pose.txt");
    let mut bad = lines.clone();
    bad[4] = bad[4].replacen(' ', " nan ", 1).split_whitespace().take(8).collect::<Vec<_>>().join(" ");
    std::fs::write(&nan, bad.join("\n")).unwrap();
    assert_fails(&["eval", path_str(&gt), path_str(&nan)], &nan, "line 5");

    let back = dir.path().join("time_goes_back.txt");
    let mut bad = lines.clone();
    bad.swap(6, 7);
    std::fs::write(&back, bad.join("\n")).unwrap();
    assert_fails(&["eval", path_str(&gt), path_str(&back)], &back, "line 8");

    // KITTI poses without times against a timed file; and two KITTI files of different lengths.
    let kitti = dir.path().join("poses.kitti");
    let kitti_short = dir.path().join("short.kitti");
    let row = "1 0 0 0 0 1 0 0 0 0 1 0\n";
    std::fs::write(&kitti, row.repeat(10)).unwrap();
    std::fs::write(&kitti_short, row.repeat(9)).unwrap();
    assert_fails(&["eval", path_str(&gt), path_str(&kitti)], &kitti, "without times");
    assert_fails(&["eval", path_str(&kitti), path_str(&kitti_short)], &kitti_short, "equal counts");
}

#[test]
fn eval_cli_on_kitti_00_matches_the_library_and_the_kitti_times() {
    let Some(dir) = shared_data("evo_test_trajectories") else { return };
    let (gt, orb) = (dir.join("KITTI_00_gt.txt"), dir.join("KITTI_00_ORB.txt"));
    let v = json_of(&georay(&["eval", path_str(&gt), path_str(&orb), "--align", "se3", "--json"]));
    assert_eq!(v["association"], "index");
    assert_eq!(v["pairs"], 4541);
    // With the same times file for both, association by time pairs every pose with itself.
    let times = dir.join("KITTI_00_gt_times.txt");
    let args = ["eval", path_str(&gt), path_str(&orb), "--align", "se3", "--json", "--ref-times", path_str(&times)];
    assert_fails(&args, &orb, "without times");
    let mut timed = args.to_vec();
    timed.extend(["--est-times", path_str(&times)]);
    let w = json_of(&georay(&timed));
    assert_eq!(w["association"], "time");
    assert_eq!(w["ape"]["stats"], v["ape"]["stats"], "time and index association must agree here");
}
