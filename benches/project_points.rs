//! Projection throughput (points/s): CPU twin and GPU kernel on the same 1 M points, 8-coefficient
//! Brown-Conrady camera (the model benches/project_points_vs_opencv.py times in OpenCV).

use criterion::{Criterion, Throughput};
use georay::camera::{BrownConrady, Camera, Intrinsics};
use georay::fusion::projection::project_world_points;
use georay::geometry::Pose;
use georay::gpu::GpuContext;
use georay::kernels::project_points::ProjectPointsPipeline;
use glam::DVec3;

pub const POINTS: usize = 1_000_000;

/// Same generator as the Python script: a regular lattice in front of the camera.
pub fn lattice_points(n: usize) -> Vec<DVec3> {
    (0..n)
        .map(|i| {
            let a = (i % 1000) as f64 / 1000.0 - 0.5;
            let b = ((i / 1000) % 1000) as f64 / 1000.0 - 0.5;
            let z = 5.0 + (i % 7) as f64;
            DVec3::new(a * z, b * z * 0.6, z)
        })
        .collect()
}

pub fn camera() -> Camera {
    let d = BrownConrady::from_opencv(&[-0.28, 0.09, 0.0011, -0.0007, -0.012, 0.02, -0.003, 0.001]).unwrap();
    Camera::pinhole(1920, 1200, Intrinsics { fx: 1400.0, fy: 1398.5, cx: 961.3, cy: 598.7 }, d)
}

pub fn bench(c: &mut Criterion) {
    let points = lattice_points(POINTS);
    let cam = camera();
    let pose = Pose::IDENTITY;
    let mut group = c.benchmark_group("project_points");
    group.throughput(Throughput::Elements(POINTS as u64));
    group.bench_function("cpu_twin_1M", |b| b.iter(|| project_world_points(None, &cam, &pose, &points).unwrap()));
    match GpuContext::new() {
        Ok(ctx) => {
            let pipeline = ProjectPointsPipeline::new(&ctx).unwrap();
            eprintln!("GPU bench on {} ({})", ctx.adapter.name, ctx.adapter.device_type);
            group.bench_function("gpu_1M", |b| {
                b.iter(|| project_world_points(Some((&ctx, &pipeline)), &cam, &pose, &points).unwrap())
            });
        }
        Err(e) => eprintln!("GPU bench not run: {e}"),
    }
    group.finish();
}
