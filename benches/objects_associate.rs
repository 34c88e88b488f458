//! Object association throughput (detections/s, projection included): one image's synchronised scan
//! (a 10 Hz VLP-16 revolution, ~29 k points, and a KITTI HDL-64E scan size, 120 k) projected once
//! and 10 boxes associated, on the CPU twin and the GPU kernel.

use criterion::{Criterion, Throughput};
use georay::geometry::Pose;
use georay::gpu::GpuContext;
use georay::kernels::project_points::ProjectPointsPipeline;
use georay::objects::associate::AssociationOptions;
use georay::objects::detections::Detection;
use georay::objects::observe::{observe_image, ImageContext};

use super::project_points::{camera, lattice_points};

const BOXES: usize = 10;

fn boxes() -> Vec<Detection> {
    (0..BOXES)
        .map(|k| {
            let x = 100.0 + 170.0 * k as f64;
            Detection { class: "pole".into(), confidence: 0.9, box_px: [x, 300.0, x + 60.0, 900.0] }
        })
        .collect()
}

pub fn bench(c: &mut Criterion) {
    let cam = camera();
    let detections = boxes();
    let ctx_image = ImageContext {
        camera_name: "cam",
        image: "000000.png",
        time_s: 0.0,
        camera: &cam,
        camera_from_world: Pose::IDENTITY,
        lidar_from_world: Pose::IDENTITY,
    };
    let options = AssociationOptions::default();
    let gpu = GpuContext::new().ok();
    let pipeline = gpu.as_ref().map(|ctx| ProjectPointsPipeline::new(ctx).unwrap());
    let mut group = c.benchmark_group("objects_associate");
    group.throughput(Throughput::Elements(BOXES as u64));
    for (name, n) in [("vlp16_29k", 28_800), ("hdl64_120k", 120_000)] {
        let points = lattice_points(n);
        group.bench_function(format!("cpu_{name}_10_boxes"), |b| {
            b.iter(|| observe_image(None, &ctx_image, &points, &detections, &options).unwrap())
        });
        if let (Some(ctx), Some(p)) = (&gpu, &pipeline) {
            group.bench_function(format!("gpu_{name}_10_boxes"), |b| {
                b.iter(|| observe_image(Some((ctx, p)), &ctx_image, &points, &detections, &options).unwrap())
            });
        }
    }
    if let Some(ctx) = &gpu {
        eprintln!("objects GPU bench on {} ({})", ctx.adapter.name, ctx.adapter.device_type);
    } else {
        eprintln!("objects GPU bench not run: no adapter");
    }
    group.finish();
}
