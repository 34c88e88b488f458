//! project_points: WGSL kernel vs CPU twin vs f64 reference, at UTM-sized coordinates, for sizes 1,
//! a non-multiple of the workgroup, and 5 M points (more than one dispatch chunk).

use crate::common::Rng;
use georay::camera::{BrownConrady, Camera, Intrinsics, KannalaBrandt, RejectReason};
use georay::fusion::projection::project_world_points;
use georay::geometry::{Mounting, Pose};
use georay::gpu::GpuContext;
use georay::kernels::project_points::{ProjectPointsPipeline, ProjectedPoint};
use georay::reference;
use glam::{DQuat, DVec3};

/// GPU vs CPU twin: same f32 formulas; FMA contraction and transcendental accuracy differ (lavapipe's
/// atan/atan2 are ~20 ulp off: 2.3e-3 px measured on a 4096-px panorama).
const GPU_VS_CPU_TOL_PX: f64 = 5e-3;
/// f32 pipeline vs f64 reference: offsets up to ~150 m from the local origin at f32 (6e-8 relative).
const F32_VS_F64_TOL_PX: f64 = 1e-2;
/// Depth agreement, metres.
const DEPTH_TOL_M: f64 = 1e-4;

/// A camera 2 m above a UTM-sized position, looking roughly east-north-east and slightly down.
fn camera_from_world_utm() -> Pose {
    let world_from_body = Pose::new(DQuat::from_rotation_z(0.3), DVec3::new(512_345.678, 4_649_876.543, 102.25));
    let mount = Mounting {
        lever_arm_m: DVec3::new(1.2, 0.3, -1.9),
        base_rotation: Mounting::camera_base_rotation(DVec3::new(1.0, 0.0, 0.15)),
        boresight_rad: DVec3::new(0.001, -0.002, 0.0015),
    };
    (world_from_body * mount.body_from_sensor()).inverse()
}

/// Points in a wide cone in front of the camera (many inside, many outside the image), plus
/// behind-camera, NaN and far points sprinkled in.
fn points_around(camera_from_world: &Pose, n: usize, seed: u64) -> Vec<DVec3> {
    let world_from_camera = camera_from_world.inverse();
    let mut rng = Rng(seed);
    (0..n)
        .map(|i| {
            let p_cam = match i % 97 {
                0 => DVec3::new(rng.range(-5.0, 5.0), rng.range(-5.0, 5.0), rng.range(-20.0, -0.1)),
                1 => DVec3::new(f64::NAN, 0.0, 1.0),
                2 => DVec3::new(0.0, 0.0, rng.range(600.0, 900.0)),
                _ => {
                    let z = rng.range(2.0, 120.0);
                    DVec3::new(rng.range(-1.0, 1.0) * z, rng.range(-0.7, 0.7) * z, z)
                }
            };
            world_from_camera.transform_point(p_cam)
        })
        .collect()
}

fn pinhole_8() -> Camera {
    let d = BrownConrady::from_opencv(&[-0.28, 0.09, 0.0011, -0.0007, -0.012, 0.02, -0.003, 0.001]).unwrap();
    let mut c = Camera::pinhole(1920, 1200, Intrinsics { fx: 1400.0, fy: 1398.5, cx: 961.3, cy: 598.7 }, d);
    c.max_range_m = 500.0;
    c
}

fn fisheye() -> Camera {
    let d = KannalaBrandt { k1: -0.013, k2: 0.006, k3: -0.004, k4: 0.0009 };
    Camera::fisheye(1280, 1024, Intrinsics { fx: 420.0, fy: 419.0, cx: 640.5, cy: 511.2 }, d)
}

fn near_image_edge(camera: &Camera, p: &ProjectedPoint, tol_px: f64) -> bool {
    let (u, v) = (f64::from(p.u_px), f64::from(p.v_px));
    let (w, h) = (f64::from(camera.width_px) - 0.5, f64::from(camera.height_px) - 0.5);
    (u + 0.5).abs() < tol_px || (u - w).abs() < tol_px || (v + 0.5).abs() < tol_px || (v - h).abs() < tol_px
}

/// Compare two f32 outputs point by point; a code may differ only within `tol_px` of an image edge.
fn assert_twins_agree(camera: &Camera, gpu: &[ProjectedPoint], cpu: &[ProjectedPoint]) {
    assert_eq!(gpu.len(), cpu.len());
    let mut worst_px = 0.0f64;
    for (i, (g, c)) in gpu.iter().zip(cpu).enumerate() {
        assert_ne!(g.code, u32::MAX, "GPU output {i} not written");
        if g.code != c.code {
            assert!(near_image_edge(camera, c, GPU_VS_CPU_TOL_PX), "point {i}: gpu {g:?} cpu {c:?}");
            continue;
        }
        if g.code == 0 || g.code == RejectReason::OutsideImage.code() {
            let d = f64::from((g.u_px - c.u_px).hypot(g.v_px - c.v_px));
            worst_px = worst_px.max(d);
        }
    }
    assert!(worst_px <= GPU_VS_CPU_TOL_PX, "GPU vs CPU twin differ by {worst_px} px > {GPU_VS_CPU_TOL_PX} px");
}

/// Compare the f32 output with the f64 reference.
fn assert_matches_reference(camera: &Camera, pose: &Pose, points: &[DVec3], out: &[ProjectedPoint]) {
    let reference = reference::project_points::project_points(camera, pose, points);
    let mut projected = 0usize;
    for (i, (r, o)) in reference.iter().zip(out).enumerate() {
        match r {
            Ok(ip) => {
                if o.code != 0 {
                    assert!(near_image_edge(camera, o, F32_VS_F64_TOL_PX), "point {i}: ref {ip:?} got {o:?}");
                    continue;
                }
                projected += 1;
                let d = (ip.pixel - glam::DVec2::new(f64::from(o.u_px), f64::from(o.v_px))).length();
                assert!(d <= F32_VS_F64_TOL_PX, "point {i}: {d} px from the f64 reference (> {F32_VS_F64_TOL_PX})");
                assert!(
                    (ip.depth_m - f64::from(o.depth_m)).abs() <= DEPTH_TOL_M * ip.depth_m.max(1.0),
                    "point {i} depth"
                );
            }
            Err(reason) => {
                if o.code != reason.code() {
                    let edge = *reason == RejectReason::OutsideImage && near_image_edge(camera, o, F32_VS_F64_TOL_PX);
                    assert!(edge, "point {i}: reference rejects {reason:?}, f32 gives code {}", o.code);
                }
            }
        }
    }
    if points.len() > 100 {
        assert!(projected > points.len() / 10, "too few points landed in the image: {projected}");
    }
}

fn run_all_backends(camera: &Camera, n: usize, seed: u64, check_reference: bool) {
    let ctx = GpuContext::new().expect("tests need a wgpu adapter (lavapipe in CI)");
    let pipeline = ProjectPointsPipeline::new(&ctx).unwrap();
    let pose = camera_from_world_utm();
    let points = points_around(&pose, n, seed);
    let gpu = project_world_points(Some((&ctx, &pipeline)), camera, &pose, &points).unwrap();
    let cpu = project_world_points(None, camera, &pose, &points).unwrap();
    assert_twins_agree(camera, &gpu, &cpu);
    if check_reference {
        assert_matches_reference(camera, &pose, &points, &cpu);
        assert_matches_reference(camera, &pose, &points, &gpu);
    }
}

#[test]
fn pinhole_single_point_all_backends() {
    run_all_backends(&pinhole_8(), 1, 1, true);
}

#[test]
fn pinhole_non_multiple_of_workgroup_all_backends() {
    run_all_backends(&pinhole_8(), 1000, 2, true);
}

#[test]
fn fisheye_and_equirectangular_all_backends() {
    run_all_backends(&fisheye(), 20_011, 3, true);
    run_all_backends(&Camera::equirectangular(4096, 2048), 20_011, 4, true);
}

#[test]
fn five_million_points_cross_dispatch_chunks() {
    let ctx = GpuContext::new().expect("tests need a wgpu adapter (lavapipe in CI)");
    let pipeline = ProjectPointsPipeline::new(&ctx).unwrap();
    let n = 5_000_000;
    assert!(pipeline.max_points_per_dispatch() < n, "the test must span more than one dispatch");
    let camera = pinhole_8();
    let pose = camera_from_world_utm();
    let points = points_around(&pose, n, 5);
    let gpu = project_world_points(Some((&ctx, &pipeline)), &camera, &pose, &points).unwrap();
    let cpu = project_world_points(None, &camera, &pose, &points).unwrap();
    assert_twins_agree(&camera, &gpu, &cpu);
    assert_matches_reference(&camera, &pose, &points, &cpu);
}

#[test]
fn reject_codes_are_the_camera_models() {
    let camera = pinhole_8();
    let pose = Pose::IDENTITY;
    let points = [
        DVec3::new(0.0, 0.0, -1.0),
        DVec3::new(0.0, 0.0, 900.0),
        DVec3::new(f64::NAN, 0.0, 1.0),
        DVec3::new(0.1, 0.1, 10.0),
    ];
    let out = project_world_points(None, &camera, &pose, &points).unwrap();
    let codes: Vec<u32> = out.iter().map(|p| p.code).collect();
    assert_eq!(
        codes,
        [RejectReason::BehindCamera.code(), RejectReason::BeyondRange.code(), RejectReason::NonFinite.code(), 0]
    );
}
