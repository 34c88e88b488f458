//! splat_depth / depth maps: WGSL kernel vs CPU twin vs serial and f64 references, sizes 1, a
//! non-multiple of the workgroup and more than one dispatch chunk; occlusion semantics.

use crate::common::Rng;
use georay::camera::{BrownConrady, Camera, Intrinsics};
use georay::fusion::depth_map::{
    build_depth_map, depth_growth_per_px, project_and_splat_cpu, splat_projected_sloped, DepthMap, DepthTolerance,
};
use georay::geometry::Pose;
use georay::gpu::GpuContext;
use georay::kernels::project_points::ProjectedPoint;
use georay::kernels::splat_depth::SplatDepthPipeline;
use georay::reference;
use glam::{DQuat, DVec3};

/// GPU vs CPU projection differ by up to ~5e-3 px, so a point may land in a neighbouring pixel:
/// at most this fraction of covered pixels may disagree by more than [`DEPTH_TOL_REL`].
const PIXEL_DISAGREEMENT_MAX_FRACTION: f64 = 2e-3;
/// Relative depth agreement of a pixel (f32 depth vs f64 depth), as a fraction of the depth.
const DEPTH_TOL_REL: f64 = 1e-5;

fn camera() -> Camera {
    let d = BrownConrady::from_opencv(&[-0.12, 0.03, 0.0004, -0.0002, 0.0]).unwrap();
    Camera::pinhole(1001, 601, Intrinsics { fx: 700.0, fy: 700.0, cx: 500.3, cy: 300.6 }, d)
}

/// A camera at UTM-sized coordinates looking along world +y (camera z = world y, x = world x,
/// y = -world z).
fn camera_from_world() -> Pose {
    let r = glam::DMat3::from_cols(DVec3::X, DVec3::NEG_Z, DVec3::Y);
    let world_from_camera = Pose::new(DQuat::from_mat3(&r), DVec3::new(512_345.678, 4_649_876.543, 102.25));
    world_from_camera.inverse()
}

/// A wall 20 m ahead and a pole 8 m ahead in front of it, in camera coordinates, sampled densely.
fn wall_and_pole(n: usize, seed: u64) -> Vec<DVec3> {
    let world_from_camera = camera_from_world().inverse();
    let mut rng = Rng(seed);
    (0..n)
        .map(|i| {
            let p = if i % 5 == 0 {
                DVec3::new(rng.range(-0.2, 0.2), rng.range(-6.0, 6.0), 8.0 + rng.range(-0.1, 0.1))
            } else {
                DVec3::new(rng.range(-15.0, 15.0), rng.range(-9.0, 9.0), 20.0 + rng.range(-0.02, 0.02))
            };
            world_from_camera.transform_point(p)
        })
        .collect()
}

/// Projected points straight in pixel space (no lens), some rejected, some off-image.
fn synthetic_projected(n: usize, width: u32, height: u32, seed: u64) -> Vec<ProjectedPoint> {
    let mut rng = Rng(seed);
    (0..n)
        .map(|i| ProjectedPoint {
            u_px: rng.range(-0.5, f64::from(width) - 0.5) as f32,
            v_px: rng.range(-0.5, f64::from(height) - 0.5) as f32,
            depth_m: rng.range(0.5, 200.0) as f32,
            code: u32::from(i % 13 == 12) * 2,
        })
        .collect()
}

fn gpu() -> (GpuContext, SplatDepthPipeline) {
    let ctx = GpuContext::new().expect("tests need a wgpu adapter (lavapipe in CI)");
    let pipeline = SplatDepthPipeline::new(&ctx).unwrap();
    (ctx, pipeline)
}

fn bits(map: &DepthMap) -> Vec<u32> {
    map.depth_m.iter().map(|d| d.to_bits()).collect()
}

fn splat_bit_exact_all_backends(n: usize, radius_px: u32) {
    splat_bit_exact_all_backends_sloped(n, radius_px, 0.0);
}

fn splat_bit_exact_all_backends_sloped(n: usize, radius_px: u32, growth: f32) {
    let (ctx, pipeline) = gpu();
    let cam = camera();
    let projected = synthetic_projected(n, cam.width_px, cam.height_px, n as u64 + 7);
    let params = georay::fusion::depth_map::sloped_splat_params(&cam, radius_px, growth);
    let oracle = DepthMap::from_depth_bits(
        cam.width_px,
        cam.height_px,
        &reference::splat_depth::splat_projected(&params, &projected),
    );
    let on_gpu = splat_projected_sloped(Some((&ctx, &pipeline)), &cam, &projected, radius_px, growth).unwrap();
    let on_cpu = splat_projected_sloped(None, &cam, &projected, radius_px, growth).unwrap();
    assert!(bits(&on_cpu) == bits(&oracle), "CPU twin differs from the serial reference (n = {n})");
    assert!(bits(&on_gpu) == bits(&oracle), "GPU kernel differs from the serial reference (n = {n})");
    if n > 0 {
        assert!(on_cpu.covered_pixel_count() > 0);
    }
}

#[test]
fn splat_single_point_bit_exact_vs_reference() {
    splat_bit_exact_all_backends(1, 2);
}

#[test]
fn splat_non_multiple_of_workgroup_bit_exact_vs_reference() {
    splat_bit_exact_all_backends(1000, 1);
    splat_bit_exact_all_backends(77_777, 0);
}

#[test]
fn sloped_splat_bit_exact_vs_reference() {
    splat_bit_exact_all_backends_sloped(1, 3, 0.05);
    splat_bit_exact_all_backends_sloped(20_001, 3, 0.048);
    splat_bit_exact_all_backends_sloped(5_000, 6, 0.4);
}

#[test]
fn splat_across_dispatch_chunks_bit_exact_vs_reference() {
    let (_, pipeline) = gpu();
    let n = pipeline.max_points_per_dispatch() + 12_345;
    splat_bit_exact_all_backends(n, 1);
}

#[test]
fn splat_cpu_twin_same_bits_whatever_the_thread_count() {
    let cam = camera();
    let points = wall_and_pole(200_000, 3);
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let serial = one.install(|| build_depth_map(None, &cam, &camera_from_world(), &points, 2).unwrap());
    let parallel = build_depth_map(None, &cam, &camera_from_world(), &points, 2).unwrap();
    assert!(bits(&serial) == bits(&parallel));
}

/// Fraction of pixels covered in either map whose depths differ by more than DEPTH_TOL_REL.
fn disagreement(a: &[f64], b: &[f64]) -> f64 {
    let (mut covered, mut bad) = (0usize, 0usize);
    for (x, y) in a.iter().zip(b) {
        if x.is_finite() || y.is_finite() {
            covered += 1;
            if !(x.is_finite() && y.is_finite() && (x - y).abs() <= DEPTH_TOL_REL * x.max(*y)) {
                bad += 1;
            }
        }
    }
    bad as f64 / covered.max(1) as f64
}

fn as_f64(map: &DepthMap) -> Vec<f64> {
    map.depth_m.iter().map(|&d| f64::from(d)).collect()
}

#[test]
fn depth_map_gpu_close_to_cpu_close_to_f64_reference() {
    let (ctx, pipeline) = gpu();
    let cam = camera();
    let pose = camera_from_world();
    for (n, radius_px) in [(1usize, 0u32), (1000, 3), (300_001, 1)] {
        let points = wall_and_pole(n, n as u64);
        let on_gpu = build_depth_map(Some((&ctx, &pipeline)), &cam, &pose, &points, radius_px).unwrap();
        let on_cpu = build_depth_map(None, &cam, &pose, &points, radius_px).unwrap();
        let oracle = reference::splat_depth::depth_map_f64(&cam, &pose, &points, radius_px);
        let gpu_cpu = disagreement(&as_f64(&on_gpu), &as_f64(&on_cpu));
        let cpu_ref = disagreement(&as_f64(&on_cpu), &oracle);
        assert!(gpu_cpu <= PIXEL_DISAGREEMENT_MAX_FRACTION, "n={n}: GPU vs CPU disagree on {gpu_cpu} of pixels");
        assert!(cpu_ref <= PIXEL_DISAGREEMENT_MAX_FRACTION, "n={n}: CPU vs f64 disagree on {cpu_ref} of pixels");
        assert!(on_cpu.covered_pixel_count() >= n.min(1), "n={n}: nothing splatted");
    }
}

#[test]
fn pole_hides_the_wall_behind_it_within_tolerance() {
    let cam = camera();
    let pose = camera_from_world();
    let map = build_depth_map(None, &cam, &pose, &wall_and_pole(300_000, 9), 2).unwrap();
    let tol = DepthTolerance::default();
    let pixel = |p: DVec3| cam.project(p).unwrap().pixel;
    // Wall point right behind the pole: hidden. The pole itself and a wall point beside it: visible.
    let behind = pixel(DVec3::new(0.0, 1.0, 20.0));
    assert!(!map.is_visible(behind.x, behind.y, 20.0, &tol));
    assert!(map.is_visible(behind.x, behind.y, 8.05, &tol));
    let beside = pixel(DVec3::new(5.0, 1.0, 20.0));
    assert!(map.is_visible(beside.x, beside.y, 20.01, &tol));
    assert!(!map.is_visible(beside.x, beside.y, 20.0 + 2.0 * tol.at_m(20.0), &tol), "far behind the wall");
    let d = map.depth_at(beside.x, beside.y).unwrap();
    assert!((f64::from(d) - 20.0).abs() < 0.05, "wall depth {d}");
    assert_eq!(map.depth_at(-3.0, 10.0), None);
    assert!(!map.is_visible(-3.0, 10.0, 1.0, &tol), "outside the image");
    assert!((tol.at_m(50.0) - 2.70).abs() < 1e-12, "default tolerance 0.20 m + 5 %");
}

#[test]
fn splat_radius_too_large_is_an_error() {
    let cam = camera();
    let err = build_depth_map(None, &cam, &Pose::IDENTITY, &[DVec3::new(0.0, 0.0, 5.0)], 1000).unwrap_err();
    assert!(err.to_string().contains("splat radius"), "{err}");
}

/// A road 1.6 m below the camera from 5 to 30 m ahead (camera coordinates: y down, z forward; seen
/// at up to atan(30 / 1.6) = 86.9 deg from its normal): beyond ~23 m the flat 3 px splat of its
/// nearer neighbours hides it.
fn grazing_road(n: usize, seed: u64) -> Vec<DVec3> {
    let world_from_camera = camera_from_world().inverse();
    let mut rng = Rng(seed);
    (0..n)
        .map(|_| world_from_camera.transform_point(DVec3::new(rng.range(-6.0, 6.0), 1.6, rng.range(5.0, 30.0))))
        .collect()
}

/// Share of `points` (the map's own points) the map hides.
fn self_hidden_share(map: &DepthMap, cam: &Camera, points: &[DVec3]) -> f64 {
    let tol = DepthTolerance::default();
    let pose = camera_from_world();
    let (mut inside, mut hidden) = (0usize, 0usize);
    for p in points {
        let Ok(ip) = cam.project(pose.transform_point(*p)) else { continue };
        inside += 1;
        hidden += usize::from(!map.is_visible(ip.pixel.x, ip.pixel.y, ip.depth_m, &tol));
    }
    hidden as f64 / inside.max(1) as f64
}

#[test]
fn sloped_splat_keeps_a_grazing_road_visible_and_the_pole_hiding_the_wall() {
    let (cam, pose) = (camera(), camera_from_world());
    let growth = depth_growth_per_px(&cam, 87.0);
    assert!((f64::from(growth) - 87f64.to_radians().tan() / 700.0).abs() < 1e-9, "growth {growth}");
    let road = grazing_road(200_000, 4);
    let flat = project_and_splat_cpu(&cam, &pose, &road, 3, 0.0).unwrap();
    let sloped = project_and_splat_cpu(&cam, &pose, &road, 3, growth).unwrap();
    let (flat_hidden, sloped_hidden) = (self_hidden_share(&flat, &cam, &road), self_hidden_share(&sloped, &cam, &road));
    assert!(flat_hidden > 0.1, "the flat splat should hide the far road (hid {flat_hidden})");
    assert!(sloped_hidden < 0.01, "sloped splat hid {sloped_hidden} of the road (flat {flat_hidden})");
    // The sloped f64 reference of the whole chain agrees with the CPU map.
    let oracle = reference::splat_depth::sloped_depth_map_f64(&cam, &pose, &road, 3, f64::from(growth));
    let cpu_ref = disagreement(&as_f64(&sloped), &oracle);
    assert!(cpu_ref <= PIXEL_DISAGREEMENT_MAX_FRACTION, "sloped CPU vs f64 disagree on {cpu_ref} of pixels");
    // A pole 12 m in front of the wall still hides it.
    let map = project_and_splat_cpu(&cam, &pose, &wall_and_pole(300_000, 9), 3, growth).unwrap();
    let tol = DepthTolerance::default();
    let behind = cam.project(DVec3::new(0.0, 1.0, 20.0)).unwrap().pixel;
    assert!(!map.is_visible(behind.x, behind.y, 20.0, &tol), "the sloped splat lets the pole paint through");
}
