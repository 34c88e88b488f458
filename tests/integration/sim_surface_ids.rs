//! The simulator's surface-id images are exact visibility truth: a scene point the camera sees lands
//! on a pixel of its own object id, a hidden one on another surface; `--surface-ids` writes one
//! 16-bit PNG per camera image and the default output does not change.

use georay::sim::camera_render::{render_image, PixelRays};
use georay::sim::generate::image_times;
use georay::sim::lidar::{simulate_revolution, LidarNoise};
use georay::sim::materials::SKY_RGB;
use georay::sim::primitives::Ray;
use georay::sim::surface_ids::{render_surface_ids, SKY_SURFACE_ID};
use georay::sim::{build_world, generate, SimConfig};

/// A camera ray reaching the point within this distance sees that point.
const SEES_POINT_M: f64 = 1e-6;
/// A camera ray stopping this much short of the point is blocked by another surface.
const BLOCKED_M: f64 = 0.5;
/// Share of visible points whose pixel shows their object (the rest sit on an object's edge).
const MIN_VISIBLE_AGREEMENT: f64 = 0.97;
/// Share of hidden points whose pixel shows another object.
const MIN_HIDDEN_DISAGREEMENT: f64 = 0.97;

#[test]
fn sim_surface_ids_tell_visible_from_hidden_points() {
    let cfg = SimConfig { length_m: 60.0, image_size_px: [320, 200], ..SimConfig::default() };
    let world = build_world(&cfg);
    let lidar = &world.lidars[0];
    let noise = LidarNoise { range_sigma_m: 0.0, seed: 1, intensity: Default::default() };
    let returns: Vec<_> = (0..10)
        .flat_map(|rev| {
            simulate_revolution(&world.scene, &world.motion, &lidar.mounting, &lidar.model, world.start_s, rev, &noise)
        })
        .collect();
    let (mut visible, mut visible_agree, mut hidden, mut hidden_disagree) = (0usize, 0usize, 0usize, 0usize);
    for cam in &world.cameras {
        let rays = PixelRays::new(&cam.camera);
        let t = image_times(&world, cam)[1];
        let world_from_camera = world.motion.world_from_body(t) * cam.mounting.body_from_sensor();
        let ids = render_surface_ids(&world.scene, &rays, &world_from_camera, cam.camera.max_range_m).unwrap();
        let colors = render_image(&world.scene, &rays, &world_from_camera, cam.camera.max_range_m);
        // Sky pixels are exactly the pixels of sky colour.
        for (id, rgb) in ids.pixels().zip(colors.pixels()) {
            assert_eq!(id.0[0] == SKY_SURFACE_ID, rgb.0 == SKY_RGB, "surface id {} with colour {:?}", id.0[0], rgb.0);
        }
        let camera_from_world = world_from_camera.inverse();
        let centre = world_from_camera.translation;
        for r in &returns {
            let p = r.true_point_in_world_m;
            let Ok(projected) = cam.camera.project(camera_from_world * p) else { continue };
            let pixel = projected.pixel.round();
            let Some(id) = ids.get_pixel_checked(pixel.x as u32, pixel.y as u32) else { continue };
            let shown = u32::from(id.0[0]);
            let range_m = (p - centre).length();
            let ray = Ray { origin: centre, direction: (p - centre) / range_m };
            let hit = world.scene.cast(&ray, 1e-6, range_m + 1.0);
            let hit_m = hit.map_or(f64::INFINITY, |h| h.t_m);
            // Hidden behind another object (ids are per object: a box's back face hidden by its
            // front shows its own id).
            // The whole pixel must be covered: rays through its four corners blocked too.
            let blocked_at = |corner: glam::DVec2| {
                let Ok(d) = cam.camera.pixel_to_ray(pixel + corner) else { return false };
                let ray = Ray { origin: centre, direction: world_from_camera.transform_vector(d).normalize() };
                world
                    .scene
                    .cast(&ray, 1e-6, range_m)
                    .is_some_and(|h| h.object_id != r.object_id && h.t_m < range_m - BLOCKED_M)
            };
            let corners = [(-0.5, -0.5), (0.5, -0.5), (-0.5, 0.5), (0.5, 0.5)];
            let other_object = hit.is_some_and(|h| h.object_id != r.object_id)
                && corners.iter().all(|&(x, y)| blocked_at(glam::DVec2::new(x, y)));
            if (hit_m - range_m).abs() < SEES_POINT_M {
                visible += 1;
                visible_agree += usize::from(shown == r.object_id);
            } else if hit_m < range_m - BLOCKED_M && other_object {
                hidden += 1;
                hidden_disagree += usize::from(shown != r.object_id);
            }
        }
    }
    assert!(visible > 10_000 && hidden > 1_000, "{visible} visible, {hidden} hidden points tested");
    let agree = visible_agree as f64 / visible as f64;
    let disagree = hidden_disagree as f64 / hidden as f64;
    assert!(agree >= MIN_VISIBLE_AGREEMENT, "visible points on their own id: {agree:.4} < {MIN_VISIBLE_AGREEMENT}");
    assert!(
        disagree >= MIN_HIDDEN_DISAGREEMENT,
        "hidden points on another id: {disagree:.4} < {MIN_HIDDEN_DISAGREEMENT}"
    );
}

#[test]
fn sim_surface_ids_flag_writes_one_id_image_per_camera_image_and_default_writes_none() {
    let dir = tempfile::tempdir().unwrap();
    let base = SimConfig { length_m: 20.0, image_size_px: [64, 40], kitti_sequence: false, ..SimConfig::default() };
    let with = SimConfig { surface_ids: true, ..base.clone() };
    let (a, b) = (dir.path().join("default"), dir.path().join("with_ids"));
    let summary = generate(&base, &a, &mut |_| {}).unwrap();
    generate(&with, &b, &mut |_| {}).unwrap();
    assert!(!a.join("ground_truth/surface_ids").exists(), "default run wrote surface ids");
    let config = std::fs::read_to_string(a.join("ground_truth/config.json")).unwrap();
    assert!(!config.contains("surface_ids"), "default config.json names the flag");
    let mut images = 0;
    for cam in std::fs::read_dir(a.join("cameras")).unwrap() {
        let cam = cam.unwrap().path();
        for png in std::fs::read_dir(&cam)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "png"))
        {
            let rel = png.strip_prefix(&a).unwrap();
            // The colour images and the LiDAR are the same bytes with and without the flag.
            assert_eq!(std::fs::read(&png).unwrap(), std::fs::read(b.join(rel)).unwrap(), "{}", rel.display());
            let ids_path =
                b.join("ground_truth/surface_ids").join(cam.file_name().unwrap()).join(png.file_name().unwrap());
            let ids = image::open(&ids_path).unwrap();
            assert_eq!(ids.color(), image::ColorType::L16, "{}", ids_path.display());
            assert_eq!((ids.width(), ids.height()), (64, 40));
            images += 1;
        }
    }
    assert_eq!(images as u64, summary.images);
    for lidar in &summary.lidar_files {
        let rel = lidar.strip_prefix(&a).unwrap();
        assert_eq!(std::fs::read(lidar).unwrap(), std::fs::read(b.join(rel)).unwrap(), "{}", rel.display());
    }
}
