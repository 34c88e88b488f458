//! QC snapshot time: a 3D view of 1 M and 10 M points at 1920x1080 (render + read back + overlays:
//! marker, label, legend), as `georay intersect --snapshot` makes it, on the available adapter.

use criterion::{Criterion, Throughput};
use georay::gpu::GpuContext;
use georay::report::solution_view::{render_solution_view, NearPoints};
use georay_render::PointCloudRenderer;
use glam::Vec3;

/// Snapshot size, pixels.
const SIZE_PX: [u32; 2] = [1920, 1080];

/// A 60 m x 60 m street-like scene around the origin: ground plus two facades, with intensity.
pub fn street_points(n: usize) -> NearPoints {
    let mut positions = Vec::with_capacity(n);
    let mut intensity = Vec::with_capacity(n);
    let side = (n as f64 / 2.0).sqrt().ceil() as usize;
    for i in 0..n {
        let (a, b) = ((i % side) as f32 / side as f32, ((i / side) % side) as f32 / side as f32);
        let p = match i % 2 {
            0 => [a * 60.0 - 30.0, b * 20.0 - 10.0, 0.0],
            _ if i % 4 == 1 => [a * 60.0 - 30.0, -10.0, b * 12.0],
            _ => [a * 60.0 - 30.0, 10.0, b * 12.0],
        };
        positions.push(p);
        intensity.push(((i * 2_654_435_761) % 65_536) as f32);
    }
    NearPoints { positions_local: positions, intensity: Some(intensity) }
}

pub fn bench(c: &mut Criterion) {
    let ctx = match GpuContext::new() {
        Ok(ctx) => ctx,
        Err(e) => {
            eprintln!("render bench not run: {e}");
            return;
        }
    };
    eprintln!("render bench on {} ({})", ctx.adapter.name, ctx.adapter.device_type);
    let renderer = PointCloudRenderer::new(&ctx.device);
    let mut group = c.benchmark_group("render");
    for (name, n) in [("snapshot_1M_1920x1080", 1_000_000), ("snapshot_10M_1920x1080", 10_000_000)] {
        let points = street_points(n);
        group.throughput(Throughput::Elements(n as u64));
        group.bench_function(name, |b| {
            b.iter(|| {
                render_solution_view(
                    &renderer,
                    &ctx.device,
                    &ctx.queue,
                    &points,
                    Vec3::X,
                    18.0,
                    SIZE_PX,
                    "solution (0.00, 0.00, 0.00)",
                )
                .unwrap()
            })
        });
    }
    group.finish();
}
