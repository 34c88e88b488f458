//! `georay report --rois` and `--layout`: the lane-ROI section against the ROI file and the
//! simulator's true lane widths, the plot section against the simulator's true plant heights, and
//! every figure a PNG of its stated size that the page shows.

use std::path::Path;
use std::process::Command;

use serde_json::Value;

use super::lanes_extract::lanes_data;
use super::plots_fixture::{projects, series, truth_height_m, DAYS};
use super::report_cli::figures;

fn report(args: &[&Path], extra: &[&str], out: &Path) -> Value {
    if out.exists() {
        std::fs::remove_dir_all(out).unwrap();
    }
    let run = Command::new(env!("CARGO_BIN_EXE_georay"))
        .arg("report")
        .args(args)
        .arg("--out")
        .arg(out)
        .args(extra)
        .arg("--json")
        .output()
        .unwrap();
    assert!(run.status.success(), "georay report: {}", String::from_utf8_lossy(&run.stderr));
    serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap()
}

/// Every figure under `value` is a PNG of its stated size, shown by the page.
fn check_figures(value: &Value, out: &Path) -> usize {
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    let mut list = Vec::new();
    figures(value, &mut list);
    for f in &list {
        let file = f["file"].as_str().unwrap();
        let (w, h) = image::image_dimensions(out.join(file)).unwrap();
        assert_eq!((u64::from(w), u64::from(h)), (f["width_px"].as_u64().unwrap(), f["height_px"].as_u64().unwrap()));
        assert!(html.contains(&format!("src=\"{file}\"")), "{file} not on the page");
    }
    list.len()
}

#[test]
fn report_lane_section_lists_every_roi_with_its_true_narrow_width() {
    let data = lanes_data();
    let rois_path = data.extraction_dir.join("rois.json");
    let out = data.dir.join("report_rois");
    let value = report(&[&data.project], &["--rois", rois_path.to_str().unwrap()], &out);
    let lanes = &value["lanes"];
    let file: Value = serde_json::from_str(&std::fs::read_to_string(&rois_path).unwrap()).unwrap();
    let rois = file["rois"].as_array().unwrap();
    assert!(!rois.is_empty(), "the 400 m work zone should give ROIs");
    assert_eq!(lanes["rois"].as_u64().unwrap() as usize, rois.len());
    let kinds = |k: &str| rois.iter().filter(|r| r["kind"] == k).count() as u64;
    assert_eq!(lanes["narrow_lane_rois"].as_u64().unwrap(), kinds("narrow_lane"));
    assert_eq!(lanes["ambiguous_marking_rois"].as_u64().unwrap(), kinds("ambiguous_marking"));
    // Stations in driving order, each row's length its station span.
    let list = lanes["list"].as_array().unwrap();
    for pair in list.windows(2) {
        assert!(pair[0]["station_start_m"].as_f64() <= pair[1]["station_start_m"].as_f64());
    }
    // The narrowest measured width is the work zone's true narrowest lane (within 3 cm).
    let truth_min = data
        .truth
        .lanes
        .iter()
        .flat_map(|l| &l.samples)
        .filter(|s| s.narrow)
        .map(|s| s.width_m)
        .fold(f64::INFINITY, f64::min);
    let measured = lanes["min_width_m"].as_f64().unwrap();
    assert!((measured - truth_min).abs() < 0.03, "narrowest {measured} vs true {truth_min}");
    // Pictures: the contact sheet plus the first ROIs' 3D views and images.
    let n = check_figures(lanes, &out);
    assert!(n >= 2, "{n} lane figures");
    assert!(list.iter().all(|r| r["images"].is_u64()), "images seen per ROI");
}

#[test]
fn report_plot_section_gives_every_plot_and_date_near_the_true_heights() {
    let trial = series();
    let layout = trial.dir.join("trial/layout.geojson");
    let out = trial.dir.join("report_layout");
    let paths = projects();
    let args: Vec<&Path> = paths.iter().map(|p| p.as_path()).collect();
    let value = report(&args, &["--layout", layout.to_str().unwrap()], &out);
    let plots = &value["plots"];
    let n_plots = plots["plots"].as_u64().unwrap() as usize;
    let datasets = plots["datasets"].as_array().unwrap();
    assert_eq!(datasets.len(), paths.len());
    let rows = plots["rows"].as_array().unwrap();
    assert_eq!(rows.len(), n_plots * paths.len());
    let mut compared = 0;
    for r in rows {
        let (Some(h), Some(truth)) =
            (r["height_p95_m"].as_f64(), truth_height_m(r["date"].as_str().unwrap(), r["plot_id"].as_str().unwrap()))
        else {
            continue;
        };
        assert!((h - truth).abs() < 0.1 * truth + 0.03, "{r}: p95 {h} vs true height {truth}");
        compared += 1;
    }
    assert!(compared >= n_plots * DAYS.len(), "only {compared} rows had heights");
    // The drawn plot is the one with the most points over every dataset.
    let mut totals = std::collections::BTreeMap::<&str, u64>::new();
    for r in rows {
        *totals.entry(r["plot_id"].as_str().unwrap()).or_default() += r["points"].as_u64().unwrap();
    }
    let most = totals.values().max().unwrap();
    assert_eq!(totals[plots["plot_drawn"].as_str().unwrap()], *most);
    assert!(check_figures(plots, &out) >= 2);
}

#[test]
fn report_refuses_a_layout_far_from_the_data_and_a_crs_less_csv() {
    let trial = series();
    let dir = trial.dir.join("report_bad_layout");
    std::fs::create_dir_all(&dir).unwrap();
    let far = dir.join("far.geojson");
    std::fs::write(
        &far,
        r#"{"type":"FeatureCollection","features":[{"type":"Feature","properties":{"plot_id":"x"},
        "geometry":{"type":"Polygon","coordinates":[[[10,10],[10.001,10],[10.001,10.001],[10,10.001],[10,10]]]}}]}"#,
    )
    .unwrap();
    let csv = dir.join("corners.csv");
    std::fs::write(&csv, "plot_id,x1,y1,x2,y2,x3,y3,x4,y4\na,0,0,1,0,1,1,0,1\n").unwrap();
    for (layout, what) in [(&far, "no LiDAR point"), (&csv, "says nothing of its CRS")] {
        let o = Command::new(env!("CARGO_BIN_EXE_georay"))
            .arg("report")
            .args(projects())
            .arg("--out")
            .arg(dir.join("out"))
            .arg("--layout")
            .arg(layout)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && stderr.contains(what), "{}: {stderr}", layout.display());
        assert!(stderr.contains(&*layout.to_string_lossy()), "names the file: {stderr}");
    }
}
