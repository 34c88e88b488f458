//! `georay colorize` through the real binary: the --json summary against the output LAZ, input left
//! untouched and no temporary files, every policy, streaming (small chunks vs one chunk), bad inputs
//! (garbage image, images outside the trajectory, missing / bad project file); camera masks are in
//! colorize_masks.rs and the real KITTI frame in colorize_kitti.rs (same helpers).
//!
//! The simulated corridor (`georay sim`, 40 m, 160x100 px images) is generated once per test run
//! and decimated to every [`DECIMATE`]-th point so each colorize run takes about a second.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

use georay::fusion::colorize::{IMAGE_ID_FIELD, VIEW_COUNT_FIELD};
use georay::io::{read_point_cloud, ExtraValues, LasWriteOptions, LasWriter, PointChunk};

const BIN: &str = env!("CARGO_BIN_EXE_georay");
/// Keep every n-th simulated LiDAR point (623k -> 62k on the 40 m corridor).
const DECIMATE: usize = 10;
pub(crate) const SIM_IMAGE_W: u32 = 160;
pub(crate) const SIM_IMAGE_H: u32 = 100;
/// 3 cameras x 3 images on the 40 m corridor (2.5 s of drive, one frame per second).
pub(crate) const SIM_IMAGES: u64 = 9;
pub(crate) const UNCOLORED: u32 = u32::MAX;
/// Measured 37 % of the corridor's points coloured (the rest is out of every camera's view or
/// hidden); a floor well under it.
const MIN_COLORED_FRACTION: f64 = 0.2;

// ---------------------------------------------------------------- helpers

/// Run the binary with warnings on; never a panic, whatever the outcome.
pub(crate) fn georay(args: &[&str]) -> Output {
    let out = Command::new(BIN).args(args).env("RUST_LOG", "warn").output().expect("run georay");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "georay {args:?} panicked:\n{stderr}");
    out
}

pub(crate) fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

pub(crate) fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

/// The decimated 40 m corridor, generated once (under the cargo test tmp dir) and copied per test.
fn base_sim() -> &'static Path {
    static BASE: OnceLock<PathBuf> = OnceLock::new();
    BASE.get_or_init(|| {
        let root = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("colorize_cli_sim");
        if root.exists() {
            std::fs::remove_dir_all(&root).unwrap();
        }
        let w = SIM_IMAGE_W.to_string();
        let h = SIM_IMAGE_H.to_string();
        let out = georay(&[
            "sim",
            "--scene",
            "corridor",
            "--length-m",
            "40",
            "--image-size-px",
            w.as_str(),
            h.as_str(),
            "--no-kitti",
            "--out",
            s(&root),
        ]);
        assert!(out.status.success(), "sim failed: {}", stderr(&out));
        for rel in ["lidar/vlp16.laz", "ground_truth/vlp16_truth.laz"] {
            let path = root.join(rel);
            let full = read_point_cloud(&path).unwrap();
            let keep: Vec<usize> = (0..full.len()).step_by(DECIMATE).collect();
            write_las(&path, &select(&full, &keep));
        }
        root
    })
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), &target).unwrap();
        }
    }
}

/// A private copy of the corridor.
pub(crate) fn sim_copy() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    copy_dir(base_sim(), dir.path());
    dir
}

fn select(c: &PointChunk, keep: &[usize]) -> PointChunk {
    fn pick<T: Copy>(v: &Option<Vec<T>>, keep: &[usize]) -> Option<Vec<T>> {
        v.as_ref().map(|v| keep.iter().map(|&i| v[i]).collect())
    }
    PointChunk {
        positions_m: keep.iter().map(|&i| c.positions_m[i]).collect(),
        intensity: pick(&c.intensity, keep),
        gps_time_s: pick(&c.gps_time_s, keep),
        rgb_u16: pick(&c.rgb_u16, keep),
        classification: pick(&c.classification, keep),
        return_number: pick(&c.return_number, keep),
        number_of_returns: pick(&c.number_of_returns, keep),
        extra: Vec::new(),
    }
}

pub(crate) fn write_las(path: &Path, chunk: &PointChunk) {
    let mut w = LasWriter::create(path, LasWriteOptions::default()).unwrap();
    w.write_chunk(chunk).unwrap();
    w.finish().unwrap();
}

/// Files directly in `dir`, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

/// Coloured output fields.
pub(crate) struct Colored {
    pub(crate) chunk: PointChunk,
    pub(crate) rgb: Vec<[u16; 3]>,
    pub(crate) image_id: Vec<u32>,
    pub(crate) view_count: Vec<u16>,
}

pub(crate) fn read_colored(path: &Path) -> Colored {
    let chunk = read_point_cloud(path).unwrap();
    let rgb = chunk.rgb_u16.clone().expect("output has RGB");
    let image_id = match &chunk.extra_field(IMAGE_ID_FIELD).expect("image_id field").values {
        ExtraValues::U32(v) => v.clone(),
        other => panic!("image_id is {other:?}, expected u32"),
    };
    let view_count = match &chunk.extra_field(VIEW_COUNT_FIELD).expect("view_count field").values {
        ExtraValues::U16(v) => v.clone(),
        other => panic!("view_count is {other:?}, expected u16"),
    };
    Colored { chunk, rgb, image_id, view_count }
}

/// Run `colorize --json --backend cpu` plus `extra`; the parsed summary and the output.
pub(crate) fn colorize(project: &Path, out: &Path, extra: &[&str]) -> (serde_json::Value, Colored) {
    let mut args = vec!["colorize", s(project), "--out", s(out), "--backend", "cpu", "--json"];
    args.extend_from_slice(extra);
    let run = georay(&args);
    assert!(run.status.success(), "colorize {extra:?} failed: {}", stderr(&run));
    let summary: serde_json::Value = serde_json::from_slice(&run.stdout).expect("--json prints JSON");
    (summary, read_colored(out))
}

fn n(summary: &serde_json::Value, key: &str) -> u64 {
    summary[key].as_u64().unwrap_or_else(|| panic!("summary lacks {key}: {summary}"))
}

/// Summary counts consistent with each other and with the output; per-point field invariants.
pub(crate) fn check_output(summary: &serde_json::Value, out: &Colored, input: &PointChunk, images_in_project: u64) {
    let len = input.len() as u64;
    assert_eq!(out.chunk.len(), input.len(), "one output point per input point");
    assert_eq!(n(summary, "points_in"), len);
    assert_eq!(n(summary, "points_coloured") + n(summary, "points_uncoloured"), len);
    assert_eq!(n(summary, "images_in_project"), images_in_project);
    assert!(n(summary, "images_used") >= 1 && n(summary, "images_used") <= images_in_project);
    for i in (0..input.len()).step_by(97) {
        assert!((out.chunk.positions_m[i] - input.positions_m[i]).abs().max_element() < 1.5e-3, "point {i} moved");
    }
    assert_eq!(out.chunk.gps_time_s, input.gps_time_s, "times kept");
    let mut colored = 0u64;
    let mut ids = BTreeSet::new();
    for i in 0..out.chunk.len() {
        let (id, views, rgb) = (out.image_id[i], out.view_count[i], out.rgb[i]);
        if id == UNCOLORED {
            assert_eq!(views, 0, "uncoloured point {i} has views");
            assert_eq!(rgb, [0, 0, 0], "uncoloured point {i} has a colour");
        } else {
            assert!(views >= 1, "coloured point {i} has view_count 0");
            assert!(u64::from(id) < images_in_project, "point {i}: image_id {id} out of range");
            colored += 1;
            ids.insert(id);
        }
    }
    assert_eq!(colored, n(summary, "points_coloured"), "summary vs output coloured count");
    assert!(ids.len() as u64 <= n(summary, "images_used"));
}

// ---------------------------------------------------------------- 1: summary, files, policies, chunks

#[test]
fn colorize_cli_summary_matches_output_and_leaves_input_untouched() {
    let dir = sim_copy();
    let project = dir.path().join("project.toml");
    let input_path = dir.path().join("lidar/vlp16.laz");
    let input_bytes = std::fs::read(&input_path).unwrap();
    let input = read_point_cloud(&input_path).unwrap();
    let lidar_listing = listing(&dir.path().join("lidar"));
    let out_dir = dir.path().join("out");
    std::fs::create_dir(&out_dir).unwrap();
    // Default input: the project's LiDAR file.
    let out = out_dir.join("coloured.laz");
    let (summary, colored) = colorize(&project, &out, &[]);
    check_output(&summary, &colored, &input, SIM_IMAGES);
    assert_eq!(n(&summary, "chunks"), 1);
    assert_eq!(n(&summary, "images_undecodable"), 0);
    assert_eq!(n(&summary, "images_outside_trajectory"), 0);
    assert_eq!(summary["backend"], "cpu");
    let fraction = n(&summary, "points_coloured") as f64 / input.len() as f64;
    assert!(fraction > MIN_COLORED_FRACTION, "only {fraction:.3} of the points coloured");
    assert!(n(&summary, "visibility_tests") >= n(&summary, "points_coloured"));
    // Explicit --input gives the same output.
    let out2 = out_dir.join("coloured_explicit.laz");
    let (_, again) = colorize(&project, &out2, &["--input", s(&input_path)]);
    assert_eq!((again.rgb, again.image_id), (colored.rgb, colored.image_id), "--input vs project LiDAR");
    // Input untouched, no temporary files beside the output or the input.
    assert_eq!(std::fs::read(&input_path).unwrap(), input_bytes, "input file changed");
    assert_eq!(listing(&out_dir), ["coloured.laz", "coloured_explicit.laz"]);
    assert_eq!(listing(&dir.path().join("lidar")), lidar_listing);
}

#[test]
fn colorize_cli_every_policy_gives_valid_output_with_the_same_visibility() {
    let dir = sim_copy();
    let project = dir.path().join("project.toml");
    let input = read_point_cloud(&dir.path().join("lidar/vlp16.laz")).unwrap();
    let mut reference: Option<Vec<u16>> = None;
    for policy in ["nearest-time", "nearest-distance", "best-angle", "weighted", "medoid"] {
        let out = dir.path().join(format!("{policy}.laz"));
        let (summary, c) = colorize(&project, &out, &["--policy", policy]);
        check_output(&summary, &c, &input, SIM_IMAGES);
        assert_eq!(summary["policy"], policy.replace('-', "_"));
        // Which images see a point does not depend on the policy, only which colour it takes.
        match &reference {
            None => reference = Some(c.view_count),
            Some(r) => assert!(*r == c.view_count, "{policy}: view counts differ from nearest-time"),
        }
    }
}

/// Streaming does not change the answer: each image's depth map holds every point scanned within
/// the occluder window of it and each point's candidate images are chosen per point, so 5000-point
/// chunks give the same bytes as one chunk (tests/integration/colorize_chunking.rs checks thread
/// counts and the GPU).
#[test]
fn colorize_cli_chunk_size_does_not_change_the_output_bytes() {
    let dir = sim_copy();
    let project = dir.path().join("project.toml");
    let input = read_point_cloud(&dir.path().join("lidar/vlp16.laz")).unwrap();
    let (one_path, small_path) = (dir.path().join("one.laz"), dir.path().join("small.laz"));
    let (one_summary, _) = colorize(&project, &one_path, &[]);
    let (small_summary, small) = colorize(&project, &small_path, &["--chunk-points", "5000"]);
    check_output(&small_summary, &small, &input, SIM_IMAGES);
    assert_eq!(n(&one_summary, "chunks"), 1);
    assert_eq!(n(&small_summary, "chunks"), input.len().div_ceil(5000) as u64);
    assert_eq!(n(&small_summary, "chunks_without_images"), 0);
    assert!(std::fs::read(&one_path).unwrap() == std::fs::read(&small_path).unwrap(), "chunk size changed the output");
}

// ---------------------------------------------------------------- 3: bad input

#[test]
fn colorize_cli_garbage_image_is_warned_counted_and_skipped() {
    let dir = sim_copy();
    let project = dir.path().join("project.toml");
    let input = read_point_cloud(&dir.path().join("lidar/vlp16.laz")).unwrap();
    // Camera 0 (front_left), second image: id 1.
    std::fs::write(dir.path().join("cameras/front_left/000001.png"), b"this is not a PNG at all").unwrap();
    let out = dir.path().join("out.laz");
    let run = georay(&["colorize", s(&project), "--out", s(&out), "--backend", "cpu", "--json"]);
    assert!(run.status.success(), "garbage image failed the run: {}", stderr(&run));
    let err = stderr(&run);
    assert!(err.contains("WARN") && err.contains("000001.png"), "no warning naming the image: {err}");
    let summary: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(n(&summary, "images_undecodable"), 1);
    let c = read_colored(&out);
    check_output(&summary, &c, &input, SIM_IMAGES);
    assert!(c.image_id.iter().all(|&id| id != 1), "a point took its colour from the garbage image");
}

#[test]
fn colorize_cli_images_outside_trajectory_are_counted_or_an_error() {
    let dir = sim_copy();
    let project = dir.path().join("project.toml");
    let input = read_point_cloud(&dir.path().join("lidar/vlp16.laz")).unwrap();
    // The rear camera (third: ids would be 6..8) 1000 s after the drive.
    let times = "# image,time_s\n000000.png,303400.25\n000001.png,303401.25\n000002.png,303402.25\n";
    std::fs::write(dir.path().join("cameras/rear/timestamps.txt"), times).unwrap();
    let out = dir.path().join("out.laz");
    let (summary, c) = colorize(&project, &out, &[]);
    assert_eq!(n(&summary, "images_outside_trajectory"), 3);
    check_output(&summary, &c, &input, SIM_IMAGES);
    assert!(c.image_id.iter().all(|&id| id == UNCOLORED || id < 6), "ids of the dropped images used");
    // Every camera outside: a clear error, no output.
    for cam in ["front_left", "front_right"] {
        std::fs::write(dir.path().join(format!("cameras/{cam}/timestamps.txt")), times).unwrap();
    }
    let none = dir.path().join("none.laz");
    let run = georay(&["colorize", s(&project), "--out", s(&none), "--backend", "cpu"]);
    assert!(!run.status.success(), "no usable image accepted");
    assert!(stderr(&run).contains("trajectory"), "unclear error: {}", stderr(&run));
    assert!(!none.exists());
}

#[test]
fn colorize_cli_missing_or_bad_project_file_names_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.laz");
    let missing = dir.path().join("no_such_project.toml");
    let run = georay(&["colorize", s(&missing), "--out", s(&out)]);
    assert!(!run.status.success());
    assert!(stderr(&run).contains("no_such_project.toml"), "{}", stderr(&run));
    let bad = dir.path().join("bad_syntax.toml");
    std::fs::write(&bad, "[trajectory\npath = = 3\n").unwrap();
    let run = georay(&["colorize", s(&bad), "--out", s(&out)]);
    assert!(!run.status.success());
    assert!(stderr(&run).contains("bad_syntax.toml"), "{}", stderr(&run));
    // A valid project but a missing --input.
    let sim = sim_copy();
    let no_input = sim.path().join("nothing_here.laz");
    let run = georay(&[
        "colorize",
        s(&sim.path().join("project.toml")),
        "--out",
        s(&out),
        "--input",
        s(&no_input),
        "--backend",
        "cpu",
    ]);
    assert!(!run.status.success());
    assert!(stderr(&run).contains("nothing_here.laz"), "{}", stderr(&run));
    assert!(!out.exists());
}
