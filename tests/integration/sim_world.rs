//! The simulator's ground truth is exact: LiDAR returns lie on the surfaces they hit, scene points
//! project to pixels of their colour, outputs round-trip through georay's readers, and a seed fixes
//! every output byte whatever the thread count; `georay sim` runs and rejects bad arguments.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use georay::geometry::geodesy::{Geodetic, MappingFrame};
use georay::geometry::Pose;
use georay::io::{read_kitti_bin, read_point_cloud};
use georay::project::Project;
use georay::sim::camera_render::{render_image, PixelRays};
use georay::sim::generate::image_times;
use georay::sim::lidar::{simulate_revolution, LidarNoise, LidarReturn};
use georay::sim::primitives::Ray;
use georay::sim::{build_world, generate, SceneKind, SimConfig, World};
use georay::trajectory::kitti::read_kitti;
use georay::trajectory::sbet::{read_sbet_trajectory, SbetOptions};
use georay::trajectory::tum::read_tum;
use glam::DVec2;

/// A ray-cast hit is on its surface to within f64 round-off of scene coordinates (~100 m).
const ON_SURFACE_M: f64 = 1e-6;
/// Re-georeferencing a return with the firing-time pose reproduces its true point.
const REPROJECT_M: f64 = 1e-6;
/// Delivered LAZ (1 mm grid, interpolated trajectory) vs ground-truth LAZ (1 mm grid).
const LAZ_VS_TRUTH_M: f64 = 2e-3;
/// TUM vs SBET after reading: position and attitude.
const TUM_VS_SBET_M: f64 = 1e-3;
const TUM_VS_SBET_RAD: f64 = 1e-6;
/// Pixel-ray of a projected point vs the direction to the point, radians.
const RAY_ROUND_TRIP_RAD: f64 = 1e-6;
/// Fraction of tested scene points whose rendered pixel has their true colour.
const MIN_COLOR_AGREEMENT: f64 = 0.99;

fn no_noise() -> LidarNoise {
    LidarNoise { range_sigma_m: 0.0, seed: 1, intensity: Default::default() }
}

fn revolution(world: &World, lidar: usize, rev: u64) -> Vec<LidarReturn> {
    let l = &world.lidars[lidar];
    simulate_revolution(&world.scene, &world.motion, &l.mounting, &l.model, world.start_s, rev, &no_noise())
}

fn world_from_lidar(world: &World, lidar: usize, time_s: f64) -> Pose {
    world.motion.world_from_body(time_s) * world.lidars[lidar].mounting.body_from_sensor()
}

#[test]
fn sim_lidar_returns_lie_on_surfaces() {
    let corridor = SimConfig { length_m: 60.0, two_lidars: true, ..SimConfig::default() };
    let plots = SimConfig { scene: SceneKind::Plots, length_m: 30.0, ..SimConfig::default() };
    for cfg in [corridor, plots] {
        let world = build_world(&cfg);
        for lidar in 0..world.lidars.len() {
            for rev in [0, 7, 13] {
                let returns = revolution(&world, lidar, rev);
                assert!(returns.len() > 1000, "{:?} lidar {lidar} rev {rev}: {} returns", cfg.scene, returns.len());
                let rev_start_pose = world_from_lidar(&world, lidar, returns[0].time_s);
                let (mut worst_surface, mut worst_reproject, mut distortion) = (0.0f64, 0.0f64, 0.0f64);
                for r in &returns {
                    worst_surface = worst_surface.max(world.scene.surface_distance_m(r.true_point_in_world_m));
                    let at_firing = world_from_lidar(&world, lidar, r.time_s) * r.point_in_lidar_m;
                    worst_reproject = worst_reproject.max((at_firing - r.true_point_in_world_m).length());
                    distortion = distortion.max((rev_start_pose * r.point_in_lidar_m - at_firing).length());
                }
                let what = format!("{:?} lidar {lidar} rev {rev}", cfg.scene);
                assert!(worst_surface < ON_SURFACE_M, "{what}: true point {worst_surface:e} m off the surface");
                assert!(worst_reproject < REPROJECT_M, "{what}: firing-time pose misses by {worst_reproject:e} m");
                // One pose per revolution would be wrong: the platform moves during the sweep.
                assert!(distortion > 0.1, "{what}: no motion distortion ({distortion} m)");
            }
        }
    }
}

/// Colour of the scene seen along the camera ray through `pixel`, or None without a ray.
fn color_through(world: &World, cam: usize, world_from_camera: &Pose, pixel: DVec2) -> Option<[u8; 3]> {
    let c = &world.cameras[cam].camera;
    let ray_in_camera = c.pixel_to_ray(pixel).ok()?;
    let ray = Ray {
        origin: world_from_camera.translation,
        direction: world_from_camera.transform_vector(ray_in_camera).normalize(),
    };
    Some(world.scene.color_along(&ray, c.max_range_m))
}

#[test]
fn sim_scene_points_project_to_pixels_of_their_color() {
    let cfg = SimConfig { length_m: 60.0, image_size_px: [320, 200], ..SimConfig::default() };
    let world = build_world(&cfg);
    let candidates: Vec<LidarReturn> = (0..8).flat_map(|rev| revolution(&world, 0, rev)).collect();
    let (mut tested, mut agreeing) = (0usize, 0usize);
    for cam in 0..world.cameras.len() {
        let sim_cam = &world.cameras[cam];
        let t = image_times(&world, sim_cam)[0];
        let world_from_camera = world.motion.world_from_body(t) * sim_cam.mounting.body_from_sensor();
        let camera_from_world = world_from_camera.inverse();
        let image = render_image(
            &world.scene,
            &PixelRays::new(&sim_cam.camera),
            &world_from_camera,
            sim_cam.camera.max_range_m,
        );
        let centre = world_from_camera.translation;
        for r in &candidates {
            let p = r.true_point_in_world_m;
            let Ok(projected) = sim_cam.camera.project(camera_from_world * p) else {
                continue;
            };
            // Visible: the camera's ray towards the point hits that very point.
            let ray = Ray { origin: centre, direction: (p - centre).normalize() };
            match world.scene.cast(&ray, 1e-6, sim_cam.camera.max_range_m) {
                Some(hit) if (hit.point - p).length() < ON_SURFACE_M => {}
                _ => continue,
            }
            let pixel = projected.pixel.round();
            // Only points whose colour fills their pixel (the render samples one ray at the pixel
            // centre): the scene seen on a 5 x 5 grid over the pixel, corners included, is uniform.
            // Corners alone are not enough: brick mortar (4-5 cm) is thinner than a pixel at 20 m,
            // and distinct speckle cells often share a colour.
            let uniform = (0..25).all(|k| {
                let offset = DVec2::new(f64::from(k % 5), f64::from(k / 5)) * 0.25 - 0.5;
                color_through(&world, cam, &world_from_camera, pixel + offset) == Some(r.true_rgb)
            });
            if !uniform {
                continue;
            }
            let ray_in_camera = sim_cam.camera.pixel_to_ray(projected.pixel).expect("projected pixel has a ray");
            let to_point = (camera_from_world * p).normalize();
            let angle = ray_in_camera.angle_between(to_point);
            assert!(angle < RAY_ROUND_TRIP_RAD, "pixel_to_ray(project(p)) is {angle:e} rad off (camera {cam})");
            tested += 1;
            let rendered = image.get_pixel(pixel.x as u32, pixel.y as u32).0;
            if rendered == r.true_rgb {
                agreeing += 1;
            }
        }
    }
    let fraction = agreeing as f64 / tested.max(1) as f64;
    eprintln!("sim colour agreement: {agreeing} / {tested} visible scene points ({:.4})", fraction);
    assert!(tested >= 500, "only {tested} visible scene points with a uniform pixel");
    assert!(
        fraction >= MIN_COLOR_AGREEMENT,
        "{agreeing} / {tested} = {fraction:.4} of scene points land on a pixel of their colour (< {MIN_COLOR_AGREEMENT})"
    );
}

fn tiny(seed: u64) -> SimConfig {
    SimConfig {
        length_m: 30.0,
        image_size_px: [64, 40],
        seed,
        lidar_range_sigma_m: 0.0,
        gnss_position_walk_m_per_sqrt_s: 0.0,
        ins_attitude_walk_rad_per_sqrt_s: 0.0,
        ..SimConfig::default()
    }
}

fn run(cfg: &SimConfig, dir: &Path) -> georay::sim::SimSummary {
    generate(cfg, dir, &mut |_| {}).expect("simulation writes its outputs")
}

#[test]
fn sim_output_round_trips_through_readers() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let cfg = tiny(1);
    let summary = run(&cfg, dir);
    let index: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("index.json")).unwrap()).unwrap();

    let delivered = read_point_cloud(&dir.join("lidar/vlp16.laz")).unwrap();
    let truth = read_point_cloud(&dir.join("ground_truth/vlp16_truth.laz")).unwrap();
    assert_eq!(delivered.positions_m.len() as u64, index["lidar_points"].as_u64().unwrap());
    assert_eq!(delivered.positions_m.len() as u64, summary.lidar_points);
    assert_eq!(truth.positions_m.len(), delivered.positions_m.len());
    assert!(summary.lidar_points > 10_000, "{} points", summary.lidar_points);
    let worst =
        delivered.positions_m.iter().zip(&truth.positions_m).map(|(a, b)| (*a - *b).length()).fold(0.0, f64::max);
    assert!(worst < LAZ_VS_TRUTH_M, "delivered vs true points differ by {worst} m (noise off)");
    assert_eq!(delivered.gps_time_s, truth.gps_time_s);

    let tum = read_tum(&dir.join("trajectory/trajectory.tum")).unwrap();
    let [lat, lon, h] = cfg.origin_lat_lon_h;
    let options = SbetOptions {
        frame: Some(MappingFrame::LocalEnu { origin: Geodetic::from_degrees(lat, lon, h) }),
        ..SbetOptions::default()
    };
    let sbet = read_sbet_trajectory(&dir.join("trajectory/sbet.out"), &options).unwrap();
    assert_eq!(tum.len(), sbet.len());
    for (i, (a, b)) in tum.poses().iter().zip(sbet.poses()).enumerate() {
        assert!((tum.times_s()[i] - sbet.times_s()[i]).abs() < 1e-6, "time of pose {i}");
        let dp = (a.translation - b.translation).length();
        let da = a.rotation.angle_between(b.rotation);
        assert!(dp < TUM_VS_SBET_M && da < TUM_VS_SBET_RAD, "pose {i}: TUM vs SBET {dp} m, {da} rad");
    }

    let project = Project::load(&summary.project).unwrap();
    assert_eq!(project.cameras.len(), 3);
    let mut images = 0u64;
    for cam in &project.cameras {
        let times = cam.read_image_times().unwrap();
        assert!(!times.is_empty(), "camera {} lists no images", cam.name);
        for t in times {
            let img = image::open(cam.images.join(&t.image)).unwrap().to_rgb8();
            assert_eq!(img.dimensions(), (64, 40), "{}", t.image);
            images += 1;
        }
    }
    assert_eq!(images, index["images"].as_u64().unwrap());

    let kitti = dir.join("kitti/vlp16");
    let poses_lines = std::fs::read_to_string(kitti.join("poses.txt")).unwrap().lines().count();
    let mut bins: Vec<PathBuf> =
        std::fs::read_dir(kitti.join("velodyne")).unwrap().map(|e| e.unwrap().path()).collect();
    bins.sort();
    assert_eq!(bins.len(), poses_lines);
    assert_eq!(bins.len() as u64, index["kitti_scans"].as_u64().unwrap());
    let mut kitti_points = 0;
    for bin in &bins {
        let (chunk, skipped) = read_kitti_bin(bin).unwrap();
        assert_eq!(skipped, 0);
        kitti_points += chunk.positions_m.len();
    }
    assert_eq!(kitti_points as u64, summary.lidar_points, "KITTI scans hold every return");
    let scans = read_kitti(&kitti.join("poses.txt"), Some(&kitti.join("times.txt"))).unwrap();
    assert_eq!(scans.len(), poses_lines);
    assert!(scans.poses()[0].translation.length() < 1e-9, "KITTI poses start at the identity");
}

/// Every file under `dir` by relative path; `index.json` with the folder's own path masked.
fn tree_bytes(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
                continue;
            }
            let rel = path.strip_prefix(dir).unwrap().to_path_buf();
            let mut bytes = std::fs::read(&path).unwrap();
            if rel == Path::new("index.json") {
                let text = String::from_utf8(bytes).unwrap();
                bytes = text.replace(dir.to_str().unwrap(), "<out>").into_bytes();
            }
            out.insert(rel, bytes);
        }
    }
    out
}

fn assert_same_tree(a: &BTreeMap<PathBuf, Vec<u8>>, b: &BTreeMap<PathBuf, Vec<u8>>, what: &str) {
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>(), "{what}: file lists differ");
    for (path, bytes) in a {
        assert!(bytes == &b[path], "{what}: {} differs", path.display());
    }
}

#[test]
fn sim_same_seed_same_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    let dirs = ["a", "b", "other_seed", "one_thread"].map(|d| tmp.path().join(d));
    run(&tiny(1), &dirs[0]);
    run(&tiny(1), &dirs[1]);
    run(&tiny(2), &dirs[2]);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    pool.install(|| run(&tiny(1), &dirs[3]));
    let a = tree_bytes(&dirs[0]);
    assert!(a.len() > 20, "{} files", a.len());
    assert_same_tree(&a, &tree_bytes(&dirs[1]), "same seed");
    assert_same_tree(&a, &tree_bytes(&dirs[3]), "1 thread vs default pool");
    let other = tree_bytes(&dirs[2]);
    let laz = Path::new("lidar/vlp16.laz");
    assert!(a[laz] != other[laz], "seed 2 wrote the same LAZ as seed 1");
}

/// The real `georay` binary with `args`.
fn run_georay(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_georay")).args(args).output().expect("the georay binary runs")
}

#[test]
fn sim_cli_small_corridor_succeeds_and_rejects_bad_args() {
    let tmp = tempfile::tempdir().unwrap();
    let out_dir = tmp.path().join("sim");
    let args = ["sim", "--scene", "corridor", "--length-m", "20", "--out", out_dir.to_str().unwrap()];
    let out = run_georay(&[&args[..], &["--no-kitti", "--image-size-px", "64", "40", "--json"]].concat());
    assert!(out.status.success(), "sim failed: {}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("not JSON ({e}): {}", String::from_utf8_lossy(&out.stdout)));
    assert!(v["lidar_points"].as_u64().unwrap() > 0, "{v}");
    assert!(v["images"].as_u64().unwrap() > 0, "{v}");
    assert_eq!(v["kitti_scans"], 0, "--no-kitti: {v}");
    assert_eq!(v["image_pixels"].as_u64().unwrap() % (64 * 40), 0, "{v}");
    let project = PathBuf::from(v["project"].as_str().unwrap());
    assert!(project.is_file(), "{}", project.display());
    for f in v["files"].as_array().unwrap() {
        assert!(Path::new(f.as_str().unwrap()).is_file(), "listed file missing: {f}");
    }

    // The simulated trajectory and cloud inspect cleanly.
    let laz = PathBuf::from(v["lidar_files"][0].as_str().unwrap());
    let inspected = run_georay(&["inspect", laz.to_str().unwrap(), "--json"]);
    assert!(inspected.status.success(), "inspect {}: {}", laz.display(), String::from_utf8_lossy(&inspected.stderr));
    let cloud: serde_json::Value = serde_json::from_slice(&inspected.stdout).unwrap();
    assert_eq!(cloud["facts"]["point_count"], v["lidar_points"], "{cloud}");

    for (bad, message) in [
        (vec!["--length-m", "5"], "--length-m"),
        (vec!["--length-m", "nan"], "--length-m"),
        (vec!["--length-m", "50", "--image-size-px", "8", "40"], "--image-size-px"),
        (vec!["--length-m", "50", "--scene", "moon"], "moon"),
    ] {
        let bad_dir = tmp.path().join("bad");
        let mut args = vec!["sim", "--out", bad_dir.to_str().unwrap()];
        args.extend(&bad);
        let out = run_georay(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "sim {bad:?} succeeded");
        assert!(!err.contains("panicked"), "sim {bad:?} panicked: {err}");
        assert!(err.contains(message), "sim {bad:?}: stderr does not mention {message}: {err}");
    }
}
