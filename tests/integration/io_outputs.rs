//! Outputs never overwrite inputs, and an unusable output fails before the work starts.

use std::path::Path;
use std::process::{Command, Output};

use georay::io::{write_kitti_bin, PointChunk};

fn georay(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_georay")).args(args).output().expect("the georay binary runs")
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn refused(out: &Output, what: &str) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(3), "{what}: exit 3 (bad input) expected: {stderr}");
    assert!(stderr.contains("output "), "{what}: names the output: {stderr}");
    stderr
}

fn cloud(path: &Path) {
    let positions_m = (0..50).map(|i| glam::DVec3::new(f64::from(i), f64::from(i % 7), 0.5)).collect();
    let c = PointChunk { positions_m, ..Default::default() };
    write_kitti_bin(path, &c).unwrap();
}

#[test]
fn io_output_that_is_an_input_is_refused_by_path_link_and_inode() {
    let dir = tempfile::tempdir().unwrap();
    let (src, tgt) = (dir.path().join("a.bin"), dir.path().join("b.bin"));
    cloud(&src);
    cloud(&tgt);
    let before = std::fs::read(&src).unwrap();
    let hard = dir.path().join("hard.bin");
    std::fs::hard_link(&src, &hard).unwrap();
    let sym = dir.path().join("sym.bin");
    std::os::unix::fs::symlink(&src, &sym).unwrap();
    std::fs::create_dir(dir.path().join("sub")).unwrap();
    let dotted = dir.path().join("sub/../a.bin");
    for out in [&src, &tgt, &hard, &sym, &dotted] {
        let o = georay(&["register", s(&src), s(&tgt), "--aligned-out", s(out), "--backend", "cpu"]);
        let stderr = refused(&o, &out.display().to_string());
        assert!(stderr.contains("is the input"), "{stderr}");
    }
    assert_eq!(std::fs::read(&src).unwrap(), before, "the input is untouched");
    // eval: the ground truth and an estimate are inputs too.
    let gt = dir.path().join("gt.tum");
    std::fs::write(&gt, "0 0 0 0 0 0 0 1\n1 1 0 0 0 0 0 1\n2 2 0 0 0 0 0 1\n").unwrap();
    let est = dir.path().join("est.tum");
    std::fs::copy(&gt, &est).unwrap();
    for out in [&gt, &est] {
        refused(&georay(&["eval", s(&gt), s(&est), "--aligned-out", s(out)]), "eval");
    }
    assert_eq!(std::fs::read(&est).unwrap(), std::fs::read(&gt).unwrap());
}

#[test]
fn io_unusable_output_fails_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    // The source is garbage: an output error (not a read error) proves the check comes first.
    let garbage = dir.path().join("garbage.bin");
    std::fs::write(&garbage, b"not a scan").unwrap();
    let a_file = dir.path().join("file.txt");
    std::fs::write(&a_file, "x").unwrap();
    let a_dir = dir.path().join("folder.las");
    std::fs::create_dir(&a_dir).unwrap();
    let cases = [
        (a_dir.clone(), "is a folder"),
        (dir.path().join("missing/out.las"), "cannot be written"),
        (a_file.join("out.las"), "cannot be written"),
    ];
    for (out, why) in &cases {
        let o = georay(&["register", s(&garbage), s(&garbage), "--aligned-out", s(out)]);
        let stderr = refused(&o, why);
        assert!(stderr.contains(why) && stderr.contains(s(out)), "{why}: {stderr}");
    }
    // Output folders: a file where a folder is wanted.
    let o = georay(&["sim", "--length-m", "20", "--out", s(&a_file)]);
    assert!(refused(&o, "sim").contains("is a file"));
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .filter(|n| n.to_string_lossy().contains(georay::io::TEMP_MARKER))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn io_colorize_out_that_is_its_input_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let sim = crate::common::tiny_sim(dir.path());
    let project = sim.join("project.toml");
    let lidar = sim.join("lidar/vlp16.laz");
    let before = std::fs::read(&lidar).unwrap();
    // Its default input (the project's first LiDAR file), then the same file given by --input.
    refused(&georay(&["colorize", s(&project), "--out", s(&lidar), "--backend", "cpu"]), "default input");
    let via_dots = sim.join("lidar/../lidar/vlp16.laz");
    refused(&georay(&["colorize", s(&project), "--input", s(&lidar), "--out", s(&via_dots)]), "--input");
    refused(&georay(&["colorize", s(&project), "--out", s(&project)]), "the project file");
    assert_eq!(std::fs::read(&lidar).unwrap(), before);
}

#[test]
fn io_every_writing_command_states_its_overwrite_policy() {
    for command in ["colorize", "register", "eval", "sim", "qc", "backproject", "intersect"] {
        let out = georay(&[command, "--help"]);
        let help = String::from_utf8_lossy(&out.stdout);
        assert!(out.status.success() && help.contains("replaced"), "{command} --help:\n{help}");
    }
}

/// A full disk (ENOSPC): a 64 KiB tmpfs, mounted where this machine lets the tests (root, as in CI).
#[test]
fn io_full_disk_is_reported_with_the_path_and_leaves_no_partial_file() {
    let dir = tempfile::tempdir().unwrap();
    let full = dir.path().join("full");
    std::fs::create_dir(&full).unwrap();
    let mounted = Command::new("mount").args(["-t", "tmpfs", "-o", "size=64k", "tmpfs", s(&full)]).output();
    if !mounted.is_ok_and(|o| o.status.success()) {
        eprintln!("cannot mount a small tmpfs here (not root?): the ENOSPC check did not run");
        return;
    }
    let (src, tgt) = (dir.path().join("a.bin"), dir.path().join("b.bin"));
    let positions_m = (0..20_000).map(|i| glam::DVec3::new(f64::from(i) * 0.01, f64::from(i % 97), 0.5)).collect();
    write_kitti_bin(&src, &PointChunk { positions_m, ..Default::default() }).unwrap();
    std::fs::copy(&src, &tgt).unwrap();
    let out = full.join("aligned.las");
    let o = georay(&["register", s(&src), s(&tgt), "--aligned-out", s(&out), "--backend", "cpu"]);
    let listing: Vec<_> = std::fs::read_dir(&full).unwrap().map(|e| e.unwrap().file_name()).collect();
    let _ = Command::new("umount").arg(&full).status();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains(s(&out)) && stderr.contains("No space left on device"), "{stderr}");
    assert!(listing.is_empty(), "nothing left on the full disk: {listing:?}");
}
