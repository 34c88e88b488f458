//! The README's main command: `georay demo` builds its dataset, projects LiDAR into an image on
//! the requested backend and indexes what it wrote, with at most one wgpu device for the whole run.

use std::process::Command;

/// `georay demo --backend BACKEND --json --out DIR/demo`: the printed index.
fn demo(backend: &str, dir: &std::path::Path) -> serde_json::Value {
    let run = Command::new(env!("CARGO_BIN_EXE_georay"))
        .args(["demo", "--backend", backend, "--json", "--out"])
        .arg(dir.join("demo"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "demo --backend {backend} failed: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let index: serde_json::Value = serde_json::from_slice(&run.stdout).expect("--json prints the index");
    // Compute, the renderer and every step share the process's one device.
    let devices = index["devices_created"].as_u64().unwrap();
    assert!(devices <= 1, "--backend {backend}: {devices} wgpu devices in one run: {index}");
    index
}

#[test]
fn demo_auto_backend_creates_one_device_and_draws_the_colored_view() {
    let dir = tempfile::tempdir().unwrap();
    let index = demo("auto", dir.path());
    // Under auto the renderer draws with the device resolve opened, even where compute is the CPU twin.
    let view = &index["colorize"]["view"];
    assert!(view["png"].as_str().is_some(), "auto draws the coloured view: {index}");
    let backend = index["backend"].as_str().unwrap();
    assert!(backend == "cpu" || backend.starts_with("gpu"), "{index}");
}

#[test]
fn demo_runs_on_the_gpu_backend_and_indexes_its_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("demo");
    let index = demo("gpu", dir.path());
    assert!(index["backend"].as_str().unwrap().starts_with("gpu"), "{index}");
    assert!(index["lidar_points"].as_u64().unwrap() > 1_000_000, "{index}");
    assert!(index["images"].as_u64().unwrap() >= 30, "3 cameras at 1 Hz over ~10 s: {index}");
    let drawn = index["overlay"]["points_drawn"].as_u64().unwrap();
    assert!(drawn > 10_000, "points on the overlay: {drawn}");
    let overlay = image::open(index["overlay"]["png"].as_str().unwrap()).expect("overlay PNG decodes").to_rgb8();
    assert_eq!(overlay.dimensions(), (640, 400));
    // ICP of two consecutive simulated scans recovers their true relative pose.
    let reg = &index["registration"];
    assert!(reg["error_m"].as_f64().unwrap() < 0.05, "ICP error: {reg}");
    assert!(reg["error_deg"].as_f64().unwrap() < 0.5, "ICP error: {reg}");
    // The demo's calibration is the true one: QC agreement is sub-pixel.
    let qc = &index["calibration_qc"];
    assert!(qc["observations"].as_u64().unwrap() > 10, "{qc}");
    assert!(qc["mean_error_px"].as_f64().unwrap() < 0.5, "{qc}");
    // Colourisation: most points coloured, the rest in the documented uncoloured state.
    let c = &index["colorize"]["summary"];
    let (points_in, colored) = (c["points_in"].as_u64().unwrap(), c["points_coloured"].as_u64().unwrap());
    assert_eq!(points_in, index["lidar_points"].as_u64().unwrap(), "{c}");
    assert_eq!(points_in, colored + c["points_uncoloured"].as_u64().unwrap(), "{c}");
    assert!(colored * 10 > points_in * 7, "at least 70% coloured: {c}");
    // The picture of the coloured cloud: its pixels carry the images' colours (saturated ones such as
    // the yellow centre line, green trees, red brick), not only the grey of uncoloured points.
    let view = &index["colorize"]["view"];
    let picture = image::open(view["png"].as_str().unwrap()).expect("picture PNG decodes").to_rgb8();
    assert_eq!(picture.dimensions(), (1600, 900));
    let saturated = picture.pixels().filter(|p| p.0.iter().max().unwrap() - p.0.iter().min().unwrap() > 60).count();
    assert!(saturated > 5_000, "{saturated} saturated pixels in the coloured view: {view}");
    assert!(view["points_drawn"].as_u64().unwrap() * 2 >= points_in - 1, "every 2nd point drawn: {view}");
    // The QC report folder: its page, its data, and the simulator's check points passing QC.
    let report = &index["report"];
    assert!(std::path::Path::new(report["index_html"].as_str().unwrap()).is_file(), "{report}");
    assert!(std::path::Path::new(report["report_json"].as_str().unwrap()).is_file(), "{report}");
    assert!(report["figures"].as_u64().unwrap() >= 10, "{report}");
    assert_eq!(report["qc_verdict"], "pass", "{report}");
    let on_disk: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("index.json")).unwrap()).unwrap();
    assert_eq!(on_disk, index, "index.json matches the printed summary");
    for key in ["project", "dataset"] {
        assert!(std::path::Path::new(index[key].as_str().unwrap()).exists(), "{key} missing");
    }
    // Nothing half-written is left behind by the atomic writers.
    let leftovers: Vec<_> = walk(&out)
        .into_iter()
        .filter(|p| p.file_name().unwrap().to_string_lossy().contains(georay::io::TEMP_MARKER))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
}

fn walk(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            out.extend(walk(&path));
        } else {
            out.push(path);
        }
    }
    out
}
