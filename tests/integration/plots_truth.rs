//! `sim --scene plots --dates` and `georay plots` against the simulator's exact truth: one project
//! per date and platform in one mapping frame, plot corners projected within 0.5 px of the true
//! camera's projection, p95 canopy height within 5 cm of the true plant height, sampled plots
//! dropping, each date's images from that date's dataset only.

use georay::camera::Camera;
use georay::sim::plots::plot_boundaries;
use georay::sim::plots_series::{dataset_config, PLATFORMS};
use georay::sim::{build_world, PlotsPlatform};
use glam::{DVec2, DVec3};

use super::plots_fixture::{projects, run_plots, series, truth_height_m, DAYS};

/// Corner agreement asked by the issue, pixels.
const CORNER_TOLERANCE_PX: f64 = 0.5;
/// p95 canopy height agreement asked by the issue, metres.
const P95_TOLERANCE_M: f64 = 0.05;

#[test]
fn sim_dates_write_one_project_per_date_and_platform_in_one_frame() {
    let s = series();
    assert_eq!(s.summary.datasets.len(), DAYS.len() * PLATFORMS.len());
    let mut tomls = Vec::new();
    let mut stack = vec![s.dir.join("trial")];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let p = entry.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|e| e == "toml") {
                tomls.push(p);
            }
        }
    }
    tomls.sort();
    let mut expected = projects();
    expected.sort();
    assert_eq!(tomls, expected, "exactly one project.toml per dataset and no other .toml");
    let loaded: Vec<georay::project::Project> =
        expected.iter().map(|p| georay::project::Project::load(p).unwrap()).collect();
    assert!(loaded.windows(2).all(|w| w[0].trajectory.frame == w[1].trajectory.frame), "one mapping frame");
    assert!(loaded[0].trajectory.frame.mapping_frame().is_some(), "the frame is stated");
    for d in &s.summary.datasets {
        let p = georay::project::Project::load(&d.project).unwrap();
        assert_eq!(p.datasets[0].date, d.date);
        assert_eq!(p.datasets[0].platform, d.platform);
    }
    assert!(s.dir.join("trial/layout.geojson").is_file());
    // Plants grow between dates; the sampled plots stand on the first date only.
    let dates: Vec<&str> = s.summary.datasets.iter().step_by(2).map(|d| d.date.as_str()).collect();
    let mut sampled = 0;
    for plot in plot_boundaries(&s.base.plots_config()) {
        let id = plot.id.to_string();
        let h: Vec<Option<f64>> = dates.iter().map(|d| truth_height_m(d, &id)).collect();
        assert!(h[0].is_some(), "plot {id} stands on the first date");
        match (h[1], h[2]) {
            (Some(a), Some(b)) => assert!(h[0].unwrap() < a && a < b, "plot {id} grows: {h:?}"),
            (None, None) => sampled += 1,
            other => panic!("plot {id}: sampled plots stay sampled: {other:?}"),
        }
    }
    assert!(sampled >= 1, "some plot is sampled");
}

/// (date, platform, plot_id) -> CSV row of stats.csv.
fn stats_rows(csv: &str) -> Vec<std::collections::HashMap<String, String>> {
    let mut lines = csv.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines.map(|l| header.iter().cloned().zip(l.split(',').map(String::from)).collect()).collect()
}

#[test]
fn p95_canopy_height_within_5_cm_of_truth_and_sampled_plots_drop() {
    let out = series().dir.join("stats_out");
    let (code, _, stderr) = run_plots(&[
        "--layout",
        series().dir.join("trial/layout.geojson").to_str().unwrap(),
        "--plot",
        "0",
        "--no-3d",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let rows = stats_rows(&std::fs::read_to_string(out.join("stats.csv")).unwrap());
    let plots = plot_boundaries(&series().base.plots_config()).len();
    assert_eq!(rows.len(), plots * DAYS.len() * PLATFORMS.len(), "every plot of every dataset");
    let (mut worst_m, mut compared, mut dropped) = (0.0f64, 0, 0);
    for r in &rows {
        let truth = truth_height_m(&r["date"], &r["plot_id"]);
        let p95 = r["height_p95_m"].parse::<f64>().ok();
        match truth {
            Some(t) => {
                let p = p95.unwrap_or_else(|| panic!("{r:?}: canopy expected (truth {t} m)"));
                assert!(
                    (p - t).abs() <= P95_TOLERANCE_M,
                    "{r:?}: p95 {p} m vs truth {t} m (bound {P95_TOLERANCE_M} m)"
                );
                worst_m = worst_m.max((p - t).abs());
                compared += 1;
            }
            None => {
                // Sampled: the canopy is gone (no canopy point, or a few stray ones).
                let cover: f64 = r["canopy_cover"].parse().unwrap();
                assert!(cover < 0.01, "{r:?}: a sampled plot keeps no canopy");
                dropped += 1;
            }
        }
    }
    eprintln!(
        "p95 canopy height: worst |p95 - truth| = {:.4} m over {compared} plot-datasets; {dropped} sampled",
        worst_m
    );
    assert!(dropped >= 2 * PLATFORMS.len(), "sampled plots seen on the later dates by both platforms");
    // The drop, plot by plot: its p95 on the first date, nothing after.
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("stats.json")).unwrap()).unwrap();
    assert_eq!(json.as_array().unwrap().len(), DAYS.len() * PLATFORMS.len());
}

/// The true camera of image time `t` in dataset (k, platform): the simulator's analytic motion and
/// true mounting, independent of the delivered trajectory, calibration and layout file.
fn true_camera(k: usize, platform: PlotsPlatform, t: f64) -> (Camera, georay::geometry::Pose) {
    let world = build_world(&dataset_config(&series().base, &DAYS, k, platform));
    let cam = &world.cameras[0];
    let world_from_camera = world.motion.world_from_body(t) * cam.mounting.body_from_sensor();
    (cam.camera, world_from_camera.inverse())
}

#[test]
fn projected_plot_corners_within_half_a_pixel_and_images_from_their_own_dataset() {
    let s = series();
    let out = s.dir.join("corners_out");
    let layout = s.dir.join("trial/layout.geojson");
    let (code, stdout, stderr) = run_plots(&[
        "--layout",
        layout.to_str().unwrap(),
        "--plot",
        "1000",
        "--no-3d",
        "--images",
        "4",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let report: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let plot = plot_boundaries(&s.base.plots_config()).into_iter().find(|p| p.id == 1000).unwrap();
    let [x0, y0] = plot.min_xy_m;
    let [x1, y1] = plot.max_xy_m;
    let corners = [DVec3::new(x0, y0, 0.0), DVec3::new(x1, y0, 0.0), DVec3::new(x1, y1, 0.0), DVec3::new(x0, y1, 0.0)];
    let (mut worst_px, mut compared) = (0.0f64, 0);
    let datasets = report["datasets"].as_array().unwrap();
    assert_eq!(datasets.len(), s.summary.datasets.len());
    for d in datasets {
        let name = d["dataset"].as_str().unwrap();
        let meta = s.summary.datasets.iter().find(|x| x.name == name).unwrap();
        let k = DAYS.iter().position(|&v| v == meta.days_after_planting).unwrap();
        let platform = PLATFORMS.into_iter().find(|p| p.name() == meta.platform).unwrap();
        let images = d["images"].as_array().unwrap();
        assert!(!images.is_empty(), "{name}: some image sees plot 1000");
        let dataset_dir = meta.project.parent().unwrap();
        let mut last_distance = 0.0;
        for im in images {
            // From this dataset only, nearest first.
            let source = std::path::PathBuf::from(im["source"].as_str().unwrap());
            assert!(source.starts_with(dataset_dir), "{name}: {source:?} is not in {dataset_dir:?}");
            let distance = im["distance_m"].as_f64().unwrap();
            assert!(distance >= last_distance, "{name}: nearest first");
            last_distance = distance;
            assert!(std::path::Path::new(im["png"].as_str().unwrap()).is_file());
            let (camera, camera_from_world) = true_camera(k, platform, im["time_s"].as_f64().unwrap());
            for (i, c) in im["polygon"]["corners_px"].as_array().unwrap().iter().enumerate() {
                let truth = camera.project(camera_from_world.transform_point(corners[i]));
                match (c.as_array(), truth) {
                    (Some(px), Ok(t)) => {
                        let got = json_px(px);
                        let e = got.distance(t.pixel);
                        assert!(
                            e <= CORNER_TOLERANCE_PX,
                            "{name} {}: corner {i} at {got} vs true {} ({e:.3} px)",
                            im["image"],
                            t.pixel
                        );
                        worst_px = worst_px.max(e);
                        compared += 1;
                    }
                    (None, Err(_)) => {}
                    // A corner within a hair of the border may fall either side.
                    (Some(px), Err(_)) if near_border(&camera, json_px(px)) => {}
                    (None, Ok(t)) if near_border(&camera, t.pixel) => {}
                    (a, b) => panic!("{name} {}: corner {i}: georay {a:?}, truth {b:?}", im["image"]),
                }
            }
            assert!(!im["polygon"]["pieces"].as_array().unwrap().is_empty(), "{name}: the boundary shows");
        }
    }
    eprintln!("plot corners: worst {worst_px:.2e} px over {compared} corner observations");
    assert!(compared >= 8, "enough corners compared: {compared}");
}

fn json_px(px: &[serde_json::Value]) -> DVec2 {
    DVec2::new(px[0].as_f64().unwrap(), px[1].as_f64().unwrap())
}

fn near_border(camera: &Camera, px: DVec2) -> bool {
    let (x, y) = (px.x, px.y);
    let (w, h) = (f64::from(camera.width_px), f64::from(camera.height_px));
    x < 1.0 || y < 1.0 || x > w - 2.0 || y > h - 2.0
}

#[test]
fn statistics_do_not_depend_on_the_chunk_size() {
    use georay::apps::plots::datasets::load_datasets;
    use georay::apps::plots::layout::{Layout, LayoutCrs};
    use georay::apps::plots::stats::{plot_stats, PlotStatsOptions};
    let s = series();
    let (datasets, frame) = load_datasets(&projects()[..1]).unwrap();
    let layout = Layout::load(&s.dir.join("trial/layout.geojson"), LayoutCrs::Wgs84, frame).unwrap();
    let files = datasets[0].lidar_files();
    let big = plot_stats(&layout, &files, &PlotStatsOptions::default()).unwrap();
    let small = plot_stats(&layout, &files, &PlotStatsOptions { chunk_points: 9_999, ..Default::default() }).unwrap();
    assert_eq!(big, small, "same statistics whatever the chunk size");
    assert!(big.iter().all(|p| p.points > 0));
}
