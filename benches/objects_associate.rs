//! Object association throughput (detections/s, projection included): one image's synchronised scan
//! (a 10 Hz VLP-16 revolution, ~29 k points, and a KITTI HDL-64E scan size, 120 k) projected once
//! and 10 boxes associated, on the CPU twin and the GPU kernel; and 100 small boxes (40 x 80 px,
//! a grid over the image) on the CPU, each box's points found by scanning every projected point
//! (the association before the pixel index) and through the pixel index, side by side.

use criterion::{Criterion, Throughput};
use georay::fusion::projection::project_world_points;
use georay::geometry::Pose;
use georay::gpu::GpuContext;
use georay::kernels::project_points::ProjectPointsPipeline;
use georay::kernels::project_points::ProjectedPoint;
use georay::objects::associate::{associate_selected, region_px, AssociationOptions};
use georay::objects::classes::{builtin_class, region_fractions};
use georay::objects::detections::Detection;
use georay::objects::observe::{observe_image, ImageContext};
use georay::objects::pixel_index::PixelIndex;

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

const SMALL_BOXES: usize = 100;

fn small_boxes() -> Vec<Detection> {
    (0..SMALL_BOXES)
        .map(|k| {
            let (x, y) = (40.0 + 180.0 * (k % 10) as f64, 40.0 + 110.0 * (k / 10) as f64);
            Detection { class: "pole".into(), confidence: 0.9, box_px: [x, y, x + 40.0, y + 80.0] }
        })
        .collect()
}

/// The selection before the index: every valid projected point tested against the region.
fn scan_all(projected: &[ProjectedPoint], [u0, u1, v0, v1]: [f64; 4]) -> Vec<usize> {
    (0..projected.len())
        .filter(|&i| {
            let (u, v) = (f64::from(projected[i].u_px), f64::from(projected[i].v_px));
            projected[i].code == 0 && u >= u0 && u < u1 && v >= v0 && v < v1
        })
        .collect()
}

/// Project once, associate every box (its points by index or by scanning all); supported count.
fn associate_boxes(
    camera: &georay::camera::Camera,
    points: &[glam::DVec3],
    boxes: &[Detection],
    indexed: bool,
) -> usize {
    let options = AssociationOptions::default();
    let projected = project_world_points(None, camera, &Pose::IDENTITY, points).unwrap();
    let index = indexed.then(|| PixelIndex::new(&projected));
    let supported = boxes.iter().filter(|d| {
        let class = builtin_class(&d.class);
        let region = region_px(d.box_px, region_fractions(class, options.central_fraction));
        let inside = match &index {
            Some(index) => index.points_in(&projected, region),
            None => scan_all(&projected, region),
        };
        associate_selected(class, &inside, &projected, points, &Pose::IDENTITY, &options).is_ok()
    });
    supported.count()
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
    for (name, n) in [("vlp16_29k", 28_800), ("hdl64_120k", 120_000)] {
        let points = lattice_points(n);
        let small = small_boxes();
        let supported = associate_boxes(&cam, &points, &small, true);
        assert_eq!(supported, associate_boxes(&cam, &points, &small, false), "the index changes no answer");
        eprintln!("objects_associate {name}: {supported} of {SMALL_BOXES} small boxes supported");
        group.throughput(Throughput::Elements(SMALL_BOXES as u64));
        for (variant, indexed) in [("scan_all", false), ("pixel_index", true)] {
            group.bench_function(format!("cpu_{name}_100_small_boxes_{variant}"), |b| {
                b.iter(|| associate_boxes(&cam, &points, &small, indexed))
            });
        }
        group.throughput(Throughput::Elements(BOXES as u64));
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
