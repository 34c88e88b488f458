//! `georay plots` end to end on the shared trial: the plot holding a point near a boundary, its
//! images, 3D views (lavapipe) and growth grid; bad input: a point outside every plot, datasets in
//! different mapping frames, a corners CSV without a CRS, an invalid layout.

use std::process::Command;

use georay::project::{FrameSpec, Project};

use super::plots_fixture::{projects, run_plots, series, DAYS};

fn layout() -> String {
    series().dir.join("trial/layout.geojson").to_string_lossy().into_owned()
}

#[test]
fn plots_by_point_writes_stats_images_3d_views_and_the_grid() {
    let out = series().dir.join("cli_out");
    // 2 cm inside plot 1's west edge (x = 7.5), beside the alley.
    let (code, stdout, stderr) =
        run_plots(&["--layout", &layout(), "--point", "7.52,1.5,0", "--json", "--out", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{stderr}");
    let report: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(report["plot_id"], "1");
    for f in ["stats.csv", "stats.json", "plot.json", "grid.png"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let views = report["views3d"].as_array().unwrap();
    assert_eq!(views.len(), DAYS.len(), "one 3D view per date");
    for v in views {
        assert!(v["points_drawn"].as_u64().unwrap() > 1000, "{v}");
        let png = image::open(v["png"].as_str().unwrap()).unwrap().to_rgb8();
        // The boundary is drawn in blue.
        assert!(png.pixels().filter(|p| p.0 == [30, 110, 255]).count() > 100, "{}: blue boundary", v["png"]);
    }
    let grid = image::open(out.join("grid.png")).unwrap();
    // 2 platform columns of 360 px beside a 110 px date column; 3 date rows of 240 px + captions.
    assert_eq!(grid.width(), 110 + 2 * (360 + 6));
    assert!(grid.height() >= 3 * 240, "{}", grid.height());
    for d in report["datasets"].as_array().unwrap() {
        let first = &d["images"][0];
        let png = image::open(first["png"].as_str().unwrap()).unwrap().to_rgb8();
        let blue = png.pixels().filter(|p| p.0 == [30, 110, 255]).count();
        assert!(blue > 50, "{}: the boundary shows in {}", d["dataset"], first["png"]);
    }
    // Every plot of the layout, every dataset, in the CSV.
    let csv = std::fs::read_to_string(out.join("stats.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 6 * DAYS.len() * 2);
}

#[test]
fn a_point_outside_every_plot_exits_3_naming_the_nearest_plot() {
    let out = series().dir.join("outside_out");
    let (code, _, stderr) =
        run_plots(&["--layout", &layout(), "--point", "6.75,1.5,0", "--no-3d", "--out", out.to_str().unwrap()]);
    assert_eq!(code, 3, "{stderr}");
    assert!(stderr.contains("outside every plot") && stderr.contains("nearest plot is '0', 0.75 m away"), "{stderr}");
    assert!(!out.join("stats.csv").exists(), "nothing written for a refused selection");
    let (code, _, stderr) =
        run_plots(&["--layout", &layout(), "--plot", "99", "--no-3d", "--out", out.to_str().unwrap()]);
    assert_eq!(code, 3, "{stderr}");
    assert!(stderr.contains("no plot '99'"), "{stderr}");
}

#[test]
fn datasets_in_different_mapping_frames_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let mut project = Project::load(&projects()[1]).unwrap();
    project.trajectory.frame = FrameSpec::Utm { zone: 32, north: true };
    let other = dir.path().join("project.toml");
    project.save(&other).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_georay"))
        .arg("plots")
        .arg(&projects()[0])
        .arg(&other)
        .args(["--layout", &layout(), "--plot", "0", "--no-3d", "--out"])
        .arg(dir.path().join("out"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{stderr}");
    assert!(stderr.contains("different mapping frames") && stderr.contains("utm zone 32N"), "{stderr}");
}

#[test]
fn bad_layouts_exit_3_naming_the_problem() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("corners.csv");
    std::fs::write(&csv, "plot_id,x1,y1,x2,y2,x3,y3,x4,y4\nA,0,0,6,0,6,3,0,3\n").unwrap();
    let out = dir.path().join("out");
    let (code, _, stderr) =
        run_plots(&["--layout", csv.to_str().unwrap(), "--plot", "A", "--no-3d", "--out", out.to_str().unwrap()]);
    assert_eq!(code, 3, "{stderr}");
    assert!(stderr.contains("--layout-epsg") && stderr.contains("--layout-frame mapping"), "{stderr}");
    let dup = dir.path().join("dup.geojson");
    let text = std::fs::read_to_string(layout()).unwrap().replace("\"plot_id\":\"1\"", "\"plot_id\":\"0\"");
    std::fs::write(&dup, text).unwrap();
    let (code, _, stderr) =
        run_plots(&["--layout", dup.to_str().unwrap(), "--plot", "0", "--no-3d", "--out", out.to_str().unwrap()]);
    assert_eq!(code, 3, "{stderr}");
    assert!(stderr.contains("feature 1 (plot_id \"0\"): duplicate plot_id (also feature 0)"), "{stderr}");
}

#[test]
fn sim_dates_usage_errors_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    for (args, expected) in [
        (vec!["--scene", "plots", "--dates", "2", "--days-after-planting", "10,20,30"], "lists 3 values"),
        (vec!["--scene", "corridor", "--dates", "2"], "needs --scene plots"),
        (vec!["--scene", "plots", "--days-after-planting", "10,20"], "add --dates 2"),
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_georay"))
            .arg("sim")
            .args(&args)
            .arg("--out")
            .arg(dir.path().join("sim"))
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
        assert!(!dir.path().join("sim/project.toml").exists(), "{args:?}: nothing written");
    }
}
