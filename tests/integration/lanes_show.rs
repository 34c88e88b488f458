//! Lane ROI snapshots against the simulator's truth: ROI points land within half a pixel of the
//! true pixels, bar colours follow the true widths, a golden snapshot holds, bad ROI files are
//! clear errors and an ROI no image sees is reported, not an error.

use std::path::Path;
use std::process::Command;

use georay::apps::lanes::rois::{CenterlinePair, Roi, RoiKind};
use georay::apps::lanes::visibility::{images_seeing, ViewOptions};
use georay::fusion::image_catalog::ImageCatalog;
use georay::fusion::sensors::project_trajectory;
use georay::project::Project;
use georay::report::lanes_draw::{pixel_of, width_class, FOOT_M, WIDTH_CLASSES};
use georay::report::lanes_snapshots::{bar_indices, draw_roi_in_image};
use georay::sim::lanes_truth::TruthLaneSample;
use georay::sim::{build_world, SceneKind, SimConfig};
use glam::{DVec2, DVec3};

use crate::lanes_extract::lanes_data;

/// Drawn ROI points against the true pixels, pixels.
const MAX_PIXEL_ERROR_PX: f64 = 0.5;
/// Bars whose true width lies this close to a class boundary are not judged, metres.
const CLASS_MARGIN_M: f64 = 0.02;
/// Golden snapshot: mean absolute difference per channel (8-bit) allowed.
const GOLDEN_MAX_MEAN_DIFF: f64 = 1.5;

/// An ROI made of truth samples of `lane` between two road stations.
fn truth_roi(lane: i32, stations: [f64; 2]) -> Roi {
    let data = lanes_data();
    let samples: Vec<&TruthLaneSample> = data
        .truth
        .lanes
        .iter()
        .find(|l| l.lane == lane)
        .unwrap()
        .samples
        .iter()
        .filter(|s| s.station_m >= stations[0] && s.station_m <= stations[1])
        .collect();
    let centerline: Vec<CenterlinePair> =
        samples.iter().map(|s| CenterlinePair { left: s.left_m, right: s.right_m, measured: true }).collect();
    Roi {
        id: 1,
        kind: RoiKind::NarrowLane,
        lane: Some(lane),
        start_pair: [samples[0].left_m, samples[0].right_m],
        end_pair: [samples[samples.len() - 1].left_m, samples[samples.len() - 1].right_m],
        widths_m: centerline.iter().map(CenterlinePair::width_m).collect(),
        centerline,
        station_m: stations,
    }
}

fn catalog() -> ImageCatalog {
    let project = Project::load(&lanes_data().project).unwrap();
    let trajectory = project_trajectory(&project).unwrap();
    ImageCatalog::from_project(&project, &trajectory).unwrap()
}

/// The simulator's true pixel of a world point: Gauss-Newton on the camera's pixel -> ray
/// (iterative undistortion, the path the renderer casts pixels with) until the ray points at it.
fn true_pixel(camera: &georay::camera::Camera, world_from_camera: &georay::geometry::Pose, p: DVec3) -> DVec2 {
    let target = world_from_camera.inverse().transform_point(p).normalize();
    let angles = |u: DVec2| {
        let r = camera.pixel_to_ray(u).unwrap();
        DVec2::new(r.x / r.z, r.y / r.z)
    };
    let goal = DVec2::new(target.x / target.z, target.y / target.z);
    let mut u = DVec2::new(f64::from(camera.width_px) * 0.5, f64::from(camera.height_px) * 0.5);
    for _ in 0..30 {
        let (f, h) = (angles(u), 1e-3);
        let jx = (angles(u + DVec2::X * h) - f) / h;
        let jy = (angles(u + DVec2::Y * h) - f) / h;
        let m = glam::DMat2::from_cols(jx, jy);
        u += m.inverse() * (goal - f);
    }
    u
}

#[test]
fn lanes_roi_points_land_within_half_a_pixel_of_the_true_pixels() {
    let data = lanes_data();
    let wz0 = data.truth.config.work_zone_m()[0];
    let roi = truth_roi(0, [wz0 + 40.0, wz0 + 52.0]);
    let catalog = catalog();
    let views = images_seeing(&catalog, &roi, &[], &ViewOptions::default()).unwrap();
    assert!(views.len() >= 4, "{} images see the ROI", views.len());
    let cfg = SimConfig { scene: SceneKind::Lanes, length_m: 400.0, ..SimConfig::default() };
    let world = build_world(&cfg);
    let mut worst: f64 = 0.0;
    let mut checked = 0;
    for v in &views {
        let image = &catalog.images[v.image_index];
        let cam = &catalog.cameras[image.camera_index];
        let sim_cam = world.cameras.iter().find(|c| c.name == cam.name).unwrap();
        let world_from_camera =
            world.motion.world_from_body(image.trajectory_time_s) * sim_cam.mounting.body_from_sensor();
        for p in roi.points() {
            let Some(drawn) = pixel_of(&cam.camera, &image.camera_from_world, DVec3::from_array(p)) else { continue };
            let truth = true_pixel(&sim_cam.camera, &world_from_camera, DVec3::from_array(p));
            worst = worst.max(drawn.distance(truth));
            checked += 1;
        }
    }
    assert!(checked > 100, "{checked} projections checked");
    assert!(worst <= MAX_PIXEL_ERROR_PX, "worst {worst:.3} px > {MAX_PIXEL_ERROR_PX} px over {checked} points");
}

/// The class colour drawn along each bar of an extracted ROI follows the truth width there.
#[test]
fn lanes_bar_colours_follow_the_truth_widths() {
    let data = lanes_data();
    let catalog = catalog();
    let truth_samples: Vec<(i32, &TruthLaneSample)> =
        data.truth.lanes.iter().flat_map(|l| l.samples.iter().map(move |s| (l.lane, s))).collect();
    let nearest_truth = |c: [f64; 3]| {
        truth_samples
            .iter()
            .map(|(_, s)| s)
            .min_by(|a, b| {
                let d = |s: &TruthLaneSample| (s.center_m()[0] - c[0]).hypot(s.center_m()[1] - c[1]);
                d(a).total_cmp(&d(b))
            })
            .unwrap()
    };
    let (mut judged, mut colours_checked) = (0, 0);
    for roi in data.extraction.rois.iter().filter(|r| r.kind == RoiKind::NarrowLane) {
        let views = images_seeing(&catalog, roi, &[], &ViewOptions::default()).unwrap();
        let Some(view) = views.iter().min_by(|a, b| a.distance_m.total_cmp(&b.distance_m)) else { continue };
        let image = draw_roi_in_image(&catalog, roi, view).unwrap();
        let cat = &catalog.images[view.image_index];
        let cam = &catalog.cameras[cat.camera_index].camera;
        for k in bar_indices(roi) {
            let pair = &roi.centerline[k];
            let c = [0, 1, 2].map(|i| 0.5 * (pair.left[i] + pair.right[i]));
            let truth_w = nearest_truth(c).width_m;
            let near_boundary =
                WIDTH_CLASSES.iter().any(|cl| (cl.range_ft[1] * FOOT_M - truth_w).abs() < CLASS_MARGIN_M);
            if near_boundary {
                continue;
            }
            let class = width_class(truth_w);
            assert_eq!(
                width_class(pair.width_m()).color,
                class.color,
                "ROI {} bar {k}: {} vs truth {truth_w}",
                roi.id,
                pair.width_m()
            );
            judged += 1;
            // On bars drawn at least 40 px long (far ones are thinner than their outline), pixels
            // 30 % and 70 % along carry the class colour.
            let ends = [pair.left, pair.right].map(|p| pixel_of(cam, &cat.camera_from_world, DVec3::from_array(p)));
            let long = matches!(ends, [Some(a), Some(b)] if a.distance(b) >= 40.0);
            for f in [0.3, 0.7].into_iter().filter(|_| long) {
                let p = DVec3::from_array(pair.left).lerp(DVec3::from_array(pair.right), f);
                let Some(px) = pixel_of(cam, &cat.camera_from_world, p) else { continue };
                let (x, y) = ((px.x + 0.5) as u32, (px.y + 0.5) as u32);
                let got = image.pixel(x, y).unwrap();
                let near = (0..3).all(|i| (i32::from(got[i]) - i32::from(class.color[i])).abs() <= 40);
                let covered = (0..3).all(|i| got[i] < 60) || got == [255, 255, 255, 255];
                assert!(near || covered, "ROI {} bar {k} at {px}: {got:?}, class {:?}", roi.id, class.color);
                colours_checked += usize::from(near);
            }
        }
    }
    assert!(judged >= 20 && colours_checked >= 20, "{judged} bars judged, {colours_checked} pixel colours checked");
}

#[test]
fn lanes_snapshot_matches_its_golden_image() {
    let data = lanes_data();
    let wz0 = data.truth.config.work_zone_m()[0];
    let roi = truth_roi(-1, [wz0 - 6.0, wz0 + 24.0]);
    let catalog = catalog();
    let views = images_seeing(&catalog, &roi, &[], &ViewOptions::default()).unwrap();
    let view = views.iter().find(|v| v.camera == "front_right" && v.distance_m < 12.0).expect("a front_right image");
    let drawn = draw_roi_in_image(&catalog, &roi, view).unwrap();
    let golden = crate::common::fixture("lanes_golden_taper.png");
    if std::env::var_os("GEORAY_BLESS").is_some() {
        georay_render::write_png(&golden, &drawn).unwrap();
    }
    let expected = image::open(&golden).unwrap().to_rgba8();
    let expected =
        georay_render::RgbaImage::from_rgba(expected.width(), expected.height(), expected.into_raw()).unwrap();
    let diff = drawn.mean_abs_diff(&expected).expect("same size");
    assert!(diff <= GOLDEN_MAX_MEAN_DIFF, "mean difference {diff:.3} > {GOLDEN_MAX_MEAN_DIFF} ({})", view.image);
}

fn georay(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_georay")).args(args).output().unwrap()
}

fn show_with(name: &str, edit: impl Fn(&mut serde_json::Value), extra: &[&str]) -> std::process::Output {
    let data = lanes_data();
    let text = std::fs::read_to_string(data.extraction_dir.join("rois.json")).unwrap();
    let mut file: serde_json::Value = serde_json::from_str(&text).unwrap();
    file["rois"].as_array_mut().unwrap().truncate(1);
    edit(&mut file["rois"][0]);
    let dir = data.dir.join("show_cases").join(name);
    std::fs::create_dir_all(&dir).unwrap();
    let rois = dir.join("rois.json");
    std::fs::write(&rois, serde_json::to_string_pretty(&file).unwrap()).unwrap();
    let mut args = vec!["lanes", "show", data.project.to_str().unwrap(), "--rois", rois.to_str().unwrap()];
    let out = dir.join("out");
    args.extend(["--out", out.to_str().unwrap()]);
    args.extend(extra);
    georay(&args)
}

fn assert_bad(out: &std::process::Output, words: &[&str]) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{stderr}");
    for w in words {
        assert!(stderr.contains(w), "{w:?} not in: {stderr}");
    }
}

#[test]
fn lanes_show_rejects_bad_roi_files_clearly() {
    let wrong_count = show_with(
        "three_points",
        |r| r["start_pair"].as_array_mut().unwrap().push(serde_json::json!([0.0, 0.0, 0.0])),
        &[],
    );
    assert_bad(&wrong_count, &["rois.json", "ROI 1", "start_pair has 3 points, expected 2"]);
    let kind = show_with("kind", |r| r["kind"] = "wide_lane".into(), &[]);
    assert_bad(&kind, &["unknown kind \"wide_lane\""]);
    let far = show_with(
        "far",
        |r| {
            r["centerline"][0]["left"] = serde_json::json!([5000.0, 5000.0, 0.0]);
            r["centerline"][0]["right"] = serde_json::json!([5003.0, 5000.0, 0.0]);
            r["widths_m"][0] = 3.0.into();
        },
        &[],
    );
    assert_bad(&far, &["ROI 1", "from the road the trajectory drove"]);
    let widths = show_with("widths", |r| r["widths_m"].as_array_mut().unwrap().pop().map(|_| ()).unwrap(), &[]);
    assert_bad(&widths, &["widths_m has"]);
}

/// An ROI on the road just behind the start, with images searched within 5 m: none sees it, which
/// the index says; the run succeeds.
#[test]
fn lanes_show_reports_an_roi_no_image_sees() {
    let out = show_with(
        "unseen",
        |r| {
            let pairs: Vec<serde_json::Value> = (0..5)
                .map(|k| {
                    let x = 5.2 + 0.2 * f64::from(k);
                    serde_json::json!({"left": [x, 0.0, 0.0], "right": [x, -3.5, 0.0], "measured": true})
                })
                .collect();
            r["centerline"] = serde_json::Value::Array(pairs);
            r["widths_m"] = serde_json::json!([3.5, 3.5, 3.5, 3.5, 3.5]);
            r["start_pair"] = serde_json::json!([[5.2, 0.0, 0.0], [5.2, -3.5, 0.0]]);
            r["end_pair"] = serde_json::json!([[6.0, 0.0, 0.0], [6.0, -3.5, 0.0]]);
        },
        &["--max-range-m", "5", "--json"],
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let index: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(index["rois_seen_by_no_image"], 1, "{index}");
    assert!(index["rois"][0]["note"].as_str().unwrap().contains("no image sees"), "{index}");
    assert!(Path::new(index["rois"][0]["view_3d_png"].as_str().unwrap()).exists());
    assert!(Path::new(index["contact_sheet"].as_str().unwrap()).exists());
}
