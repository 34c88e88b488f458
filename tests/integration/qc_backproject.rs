//! Backprojection, multi-ray intersection and calibration QC on a small simulated corridor, checked
//! against the simulator's exact poses and calibration.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use georay::fusion::backproject::{backproject_in, BackprojectOptions, ViewReject};
use georay::fusion::image_catalog::ImageCatalog;
use georay::fusion::intersect::{intersect, intersect_rays, IntersectOptions, Observation, WorldRay};
use georay::fusion::qc::{calibration_qc, lane_dash_corners, sim_calibration_qc, QcOptions};
use georay::fusion::sensors::project_trajectory;
use georay::project::Project;
use georay::sim::primitives::Shape;
use georay::sim::scene::ObjectKind;
use georay::sim::{build_world, generate, SimConfig, World};
use glam::{DVec2, DVec3};

/// Backprojected pixels must agree with the simulator's exact projection this well.
const BACKPROJECT_TOLERANCE_PX: f64 = 0.5;
/// Noise-free rays must meet at the true point this well.
const INTERSECT_TOLERANCE_M: f64 = 1e-6;
/// The boresight error the second dataset carries on its first camera.
const BORESIGHT_ERROR_DEG: f64 = 0.5;

fn config(boresight_error_deg: f64) -> SimConfig {
    SimConfig {
        length_m: 40.0,
        image_size_px: [320, 200],
        kitti_sequence: false,
        camera_boresight_error_deg: boresight_error_deg,
        ..Default::default()
    }
}

/// A dataset generated once per test process under the target's temporary folder.
struct Dataset {
    project_path: PathBuf,
    world: World,
    catalog: ImageCatalog,
}

fn generate_into(name: &str, cfg: &SimConfig) -> Dataset {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("qc_backproject").join(name);
    if dir.exists() {
        std::fs::remove_dir_all(&dir).unwrap();
    }
    std::fs::create_dir_all(&dir).unwrap();
    let summary = generate(cfg, &dir, &mut |_| {}).unwrap();
    let project = Project::load(&summary.project).unwrap();
    let trajectory = project_trajectory(&project).unwrap();
    let catalog = ImageCatalog::from_project(&project, &trajectory).unwrap();
    Dataset { project_path: summary.project, world: build_world(cfg), catalog }
}

fn clean() -> &'static Dataset {
    static DATA: OnceLock<Dataset> = OnceLock::new();
    DATA.get_or_init(|| generate_into("clean", &config(0.0)))
}

fn boresight() -> &'static Dataset {
    static DATA: OnceLock<Dataset> = OnceLock::new();
    DATA.get_or_init(|| generate_into("boresight", &config(BORESIGHT_ERROR_DEG)))
}

/// Pole bases and tops from the scene, plus lane-dash corners from ground_truth/lanes.json.
fn truth_points(data: &Dataset) -> Vec<DVec3> {
    let mut points: Vec<DVec3> = data
        .world
        .scene
        .objects
        .iter()
        .filter(|o| o.kind == ObjectKind::Pole)
        .filter_map(|o| match o.shape {
            Shape::Cylinder { base_center, height_m, .. } => Some([base_center, base_center + DVec3::Z * height_m]),
            _ => None,
        })
        .flatten()
        .collect();
    let lanes = data.project_path.parent().unwrap().join("ground_truth/lanes.json");
    points.extend(lane_dash_corners(&lanes).unwrap().into_iter().map(|c| c.point_in_world));
    points
}

/// The pixel of `point` in catalogue image `index` through the simulator's true pose and camera.
fn true_pixel(data: &Dataset, index: usize, point: DVec3, max_range_m: f64) -> Option<DVec2> {
    let image = &data.catalog.images[index];
    let cam = &data.world.cameras[image.camera_index];
    let world_from_camera =
        data.world.motion.world_from_body(image.trajectory_time_s) * cam.mounting.body_from_sensor();
    let mut camera = cam.camera;
    camera.max_range_m = max_range_m;
    camera.project(world_from_camera.inverse().transform_point(point)).ok().map(|p| p.pixel)
}

#[test]
fn qc_backprojected_truth_points_land_within_half_px_of_true_pixel_in_every_image() {
    let data = clean();
    let options = BackprojectOptions { max_range_m: 60.0, ..Default::default() };
    let (mut compared, mut worst_px) = (0, 0.0f64);
    for point in truth_points(data) {
        let result = backproject_in(&data.catalog, point, &options).unwrap();
        assert!(result.hits.windows(2).all(|w| w[0].distance_m <= w[1].distance_m), "hits sorted by distance");
        for hit in &result.hits {
            let truth = true_pixel(data, hit.image_index, point, options.max_range_m)
                .unwrap_or_else(|| panic!("{point} is in {}/{} but not in the true image", hit.camera, hit.image));
            let error_px = truth.distance(hit.pixel);
            worst_px = worst_px.max(error_px);
            assert!(error_px < BACKPROJECT_TOLERANCE_PX, "{point} in {}/{}: {error_px} px", hit.camera, hit.image);
            compared += 1;
        }
        // Completeness: every image the point truly projects into within range is a hit.
        for index in data.catalog.within_range(point, options.max_range_m) {
            if let Some(truth) = true_pixel(data, index, point, options.max_range_m) {
                let inner = truth.x > 1.0 && truth.y > 1.0 && truth.x < 318.0 && truth.y < 198.0;
                assert!(
                    !inner || result.hits.iter().any(|h| h.image_index == index),
                    "{point} truly at {truth} in image {index} but not backprojected there"
                );
            }
        }
    }
    eprintln!("backprojection: {compared} (point, image) pairs, worst {worst_px:.2e} px");
    assert!(compared >= 50, "only {compared} pairs compared");
}

#[test]
fn qc_report_subpixel_without_boresight_error_and_clear_with_half_degree() {
    let options = QcOptions::default();
    let good = sim_calibration_qc(&clean().project_path, &options).unwrap();
    eprintln!(
        "QC, no boresight error: mean {:.2e} px, max {:.2e} px over {} pairs",
        good.mean_error_px, good.max_error_px, good.observations
    );
    assert!(good.observations >= 50, "{} pairs", good.observations);
    assert!(good.max_error_px < 0.01, "no calibration error: max {} px (bound 0.01 px)", good.max_error_px);

    let data = boresight();
    let bad = sim_calibration_qc(&data.project_path, &options).unwrap();
    let json = serde_json::to_string(&bad).unwrap();
    assert!(json.contains("\"mean_error_px\""), "{json}");
    // The simulator's boresight "yaw" is about the camera's z axis (the optical axis): the image
    // rotates about the principal point, so a pixel at radius r moves by r * theta (a pan error
    // about the vertical would move every pixel by about f * tan(theta) = 198.4 * tan(0.5 deg) = 1.7 px).
    let theta_rad = BORESIGHT_ERROR_DEG.to_radians();
    let first = &data.catalog.cameras[0];
    let principal = match first.camera.model {
        georay::camera::CameraModel::Pinhole { intrinsics, .. } => DVec2::new(intrinsics.cx, intrinsics.cy),
        _ => unreachable!("the simulator's cameras are pinhole"),
    };
    let (mut sum_expected_px, mut n) = (0.0, 0);
    let corners = lane_dash_corners(&data.project_path.parent().unwrap().join("ground_truth/lanes.json")).unwrap();
    for c in &corners {
        let result = backproject_in(
            &data.catalog,
            c.point_in_world,
            &BackprojectOptions { max_range_m: options.max_range_m, ..Default::default() },
        )
        .unwrap();
        for hit in result.hits.iter().filter(|h| h.camera == first.name) {
            if let Some(truth) = true_pixel(data, hit.image_index, c.point_in_world, options.max_range_m) {
                sum_expected_px += truth.distance(principal) * theta_rad;
                n += 1;
            }
        }
    }
    let expected_mean_px = sum_expected_px / n as f64;
    for camera in &bad.cameras {
        eprintln!(
            "QC, {BORESIGHT_ERROR_DEG} deg on {}: {} mean {:.3} px, max {:.3} px ({} pairs)",
            first.name, camera.camera, camera.mean_error_px, camera.max_error_px, camera.observations
        );
        if camera.camera == first.name {
            assert!(
                (camera.mean_error_px - expected_mean_px).abs() < 0.25 * expected_mean_px,
                "mean {} px, expected about r * theta = {expected_mean_px} px (within 25 %)",
                camera.mean_error_px
            );
            assert!(camera.max_error_px > 0.5, "max {} px", camera.max_error_px);
        } else {
            assert!(camera.max_error_px < 0.01, "{}: {} px without error", camera.camera, camera.max_error_px);
        }
    }
    assert!(bad.cameras.iter().any(|c| c.camera == first.name), "first camera compared");
}

#[test]
fn qc_report_shows_f_tan_theta_for_a_half_degree_pan_error() {
    // A pan error (about the camera's y axis, image "down") shifts every pixel by about
    // f * tan(theta) = 198.4 px * tan(0.5 deg) = 1.73 px (more off-centre: f * theta / cos^2 of the off-axis angle).
    let data = clean();
    let mut project = Project::load(&data.project_path).unwrap();
    project.cameras[0].mounting.boresight_rad[1] += BORESIGHT_ERROR_DEG.to_radians();
    let delivered = ImageCatalog::from_project(&project, &project_trajectory(&project).unwrap()).unwrap();
    let corners = lane_dash_corners(&data.project_path.parent().unwrap().join("ground_truth/lanes.json")).unwrap();
    let report = calibration_qc(&delivered, &data.catalog, &corners, &QcOptions::default()).unwrap();
    let f_px = 0.62 * 320.0;
    let expected_px = f_px * BORESIGHT_ERROR_DEG.to_radians().tan();
    let first = report.cameras.iter().find(|c| c.camera == project.cameras[0].name).unwrap();
    eprintln!(
        "QC, {BORESIGHT_ERROR_DEG} deg pan on {}: mean {:.3} px, max {:.3} px, expected ~{expected_px:.3} px",
        first.camera, first.mean_error_px, first.max_error_px
    );
    assert!(
        (first.mean_error_px - expected_px).abs() < 0.2 * expected_px,
        "mean {} px, expected f * tan(theta) = {expected_px} px within 20 %",
        first.mean_error_px
    );
    assert!(report.cameras.iter().filter(|c| c.camera != first.camera).all(|c| c.max_error_px < 0.01));
}

/// Observations of `point` in every image that sees it, from the exact projection.
fn observations_of(data: &Dataset, point: DVec3) -> Vec<Observation> {
    let result =
        backproject_in(&data.catalog, point, &BackprojectOptions { max_range_m: 60.0, ..Default::default() }).unwrap();
    result
        .hits
        .iter()
        .map(|h| Observation { camera: h.camera.clone(), image: h.image.clone(), pixel: h.pixel })
        .collect()
}

#[test]
fn qc_intersection_of_noise_free_rays_returns_the_true_point() {
    let data = clean();
    let mut tested = 0;
    let mut worst_m = 0.0f64;
    for point in truth_points(data).into_iter().step_by(7) {
        let obs = observations_of(data, point);
        if obs.len() < 3 {
            continue;
        }
        let result = intersect(&data.catalog, &obs, &IntersectOptions::default()).unwrap();
        let error_m = result.point_in_world.distance(point);
        worst_m = worst_m.max(error_m);
        assert!(error_m < INTERSECT_TOLERANCE_M, "{point}: {error_m} m from {} rays", obs.len());
        assert!(result.max_residual_px < 1e-4, "noise-free residual {} px", result.max_residual_px);
        assert!(!result.degenerate, "{point}: angle {} rad", result.intersection_angle_rad);
        assert!(result.covariance_m2.is_some() && result.condition_number.is_finite());
        tested += 1;
    }
    eprintln!("intersection: {tested} points, worst {worst_m:.2e} m");
    assert!(tested >= 3, "only {tested} points seen in three or more images");
}

#[test]
fn qc_intersection_flags_near_parallel_rays_without_nan() {
    let target = DVec3::new(100.0, 0.0, 0.0);
    let origins = [DVec3::ZERO, DVec3::new(0.0, 0.01, 0.0)];
    let rays = origins.map(|o| WorldRay { origin: o, direction: (target - o).normalize() });
    let fit = intersect_rays(&rays).unwrap();
    assert!(fit.intersection_angle_rad < 1e-3 && fit.point.is_finite());
    let parallel = [DVec3::ZERO, DVec3::Y].map(|o| WorldRay { origin: o, direction: DVec3::X });
    let fit = intersect_rays(&parallel).unwrap();
    assert!(fit.singular && fit.point.is_finite(), "{fit:?}");
    // Through the project: the same pixel twice in one image is two identical rays.
    let data = clean();
    let obs = Observation {
        camera: data.catalog.cameras[0].name.clone(),
        image: data.catalog.images[0].image.clone(),
        pixel: DVec2::new(150.0, 120.0),
    };
    let result = intersect(&data.catalog, &[obs.clone(), obs], &IntersectOptions::default()).unwrap();
    assert!(result.degenerate && result.point_in_world.is_finite() && result.covariance_m2.is_none(), "{result:?}");
    let json = serde_json::to_string(&result).unwrap();
    assert!(!json.contains("NaN") && !json.contains("inf"), "{json}");
}

#[test]
fn qc_bad_input_gives_clear_answers() {
    let data = clean();
    let far = backproject_in(&data.catalog, DVec3::new(1e4, 1e4, 0.0), &BackprojectOptions::default()).unwrap();
    assert!(far.hits.is_empty() && far.candidate_images == 0 && far.total_images > 0, "{far:?}");
    let camera = data.catalog.cameras[0].name.clone();
    let image = data.catalog.images[0].image.clone();
    let ok = Observation { camera: camera.clone(), image: image.clone(), pixel: DVec2::new(100.0, 100.0) };
    let outside = Observation { pixel: DVec2::new(-5.0, 100.0), ..ok.clone() };
    let unknown = Observation { image: "no_such.png".into(), ..ok.clone() };
    let options = IntersectOptions::default();
    let message = |obs: &[Observation]| intersect(&data.catalog, obs, &options).unwrap_err().to_string();
    assert!(message(&[ok.clone(), outside]).contains("outside"), "outside the image");
    assert!(message(&[ok.clone(), unknown]).contains("no such image"), "unknown image");
    assert!(message(std::slice::from_ref(&ok)).contains("at least two"), "one observation");
    assert!(message(&[]).contains("at least two"), "no observation");
    assert!(Observation::parse(&format!("{camera}/{image}:1,2")).is_ok());
}

#[test]
fn qc_backproject_and_intersect_cli() {
    let data = clean();
    let point = truth_points(data).into_iter().find(|p| observations_of(data, *p).len() >= 2).unwrap();
    let snapshot = data.project_path.parent().unwrap().join("snapshot.png");
    let out = Command::new(env!("CARGO_BIN_EXE_georay"))
        .arg("backproject")
        .arg(&data.project_path)
        .arg(format!("--point={},{},{}", point.x, point.y, point.z))
        .arg("--json")
        .arg("--snapshot")
        .arg(&snapshot)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let hits = json["hits"].as_array().unwrap();
    assert!(hits.len() >= 2, "{json}");
    let img = image::open(&snapshot).unwrap().to_rgb8();
    assert!(img.pixels().any(|p| p.0 == [255, 0, 255]), "snapshot has the magenta marker");
    let obs = crate::common::obs_args_from_hits(hits);
    let out = Command::new(env!("CARGO_BIN_EXE_georay"))
        .arg("intersect")
        .arg(&data.project_path)
        .args(&obs)
        .arg("--json")
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let p = &json["point_in_world"];
    let got = DVec3::new(p[0].as_f64().unwrap(), p[1].as_f64().unwrap(), p[2].as_f64().unwrap());
    assert!(got.distance(point) < 1e-6, "{got} vs {point}");
    let bad = Command::new(env!("CARGO_BIN_EXE_georay"))
        .arg("intersect")
        .arg(&data.project_path)
        .arg(&obs[0])
        .output()
        .unwrap();
    assert!(!bad.status.success() && String::from_utf8_lossy(&bad.stderr).contains("at least two"));
}

#[test]
fn qc_backproject_hides_a_point_behind_a_lidar_surface() {
    let data = clean();
    let point = truth_points(data).into_iter().find(|p| observations_of(data, *p).len() >= 2).unwrap();
    let open =
        backproject_in(&data.catalog, point, &BackprojectOptions { max_range_m: 60.0, ..Default::default() }).unwrap();
    let nearest = &open.hits[0];
    // A dense 1 m patch of "LiDAR" points halfway between the nearest camera and the point.
    let center = data.catalog.images[nearest.image_index].center_in_world;
    let mid = 0.5 * (center + point);
    let patch: Vec<DVec3> = (-10..=10)
        .flat_map(|i| (-10..=10).map(move |j| mid + DVec3::new(0.0, f64::from(i) * 0.05, f64::from(j) * 0.05)))
        .collect();
    let options = BackprojectOptions { max_range_m: 60.0, occluders_in_world: Some(&patch), ..Default::default() };
    let hidden = backproject_in(&data.catalog, point, &options).unwrap();
    let miss = hidden.misses.iter().find(|m| m.camera == nearest.camera && m.image == nearest.image);
    assert_eq!(miss.map(|m| m.reason), Some(ViewReject::Occluded), "{hidden:?}");
    assert_eq!(hidden.hits.len() + hidden.misses.len(), open.hits.len() + open.misses.len());
}
