//! Backprojection query time on a 20 km corridor of 10,000 posed images (one forward camera every
//! 2 m): `backproject_in` for random points beside the road.

use criterion::Criterion;
use georay::camera::{BrownConrady, Camera, Intrinsics};
use georay::fusion::backproject::{backproject_in, BackprojectOptions};
use georay::fusion::image_catalog::{CatalogCamera, CatalogImage, ImageCatalog};
use georay::geometry::Pose;
use glam::{DMat3, DVec3};

/// Images in the corridor.
pub const IMAGES: usize = 10_000;
/// Distance between image centres, metres.
const SPACING_M: f64 = 2.0;

/// 10,000 images of one 1920x1200 pinhole camera looking along +x, 2 m above the road.
pub fn corridor_catalog() -> ImageCatalog {
    let d = BrownConrady::from_opencv(&[-0.1, 0.02, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]).unwrap();
    let camera = Camera::pinhole(1920, 1200, Intrinsics { fx: 1400.0, fy: 1400.0, cx: 960.0, cy: 600.0 }, d);
    let cameras = vec![CatalogCamera { name: "front".into(), camera, images_dir: "images".into(), mask: None }];
    // Camera x = world -y, camera y = world -z, camera z (optical axis) = world +x.
    let world_from_camera = DMat3::from_cols(DVec3::NEG_Y, DVec3::NEG_Z, DVec3::X);
    let camera_from_world = world_from_camera.transpose();
    let images = (0..IMAGES)
        .map(|i| {
            let center = DVec3::new(i as f64 * SPACING_M, 0.0, 2.0);
            CatalogImage {
                camera_index: 0,
                image: format!("{i:06}.jpg"),
                camera_time_s: i as f64 * 0.2,
                trajectory_time_s: i as f64 * 0.2,
                camera_from_world: Pose::from_mat3_translation(camera_from_world, -(camera_from_world * center)),
                center_in_world: center,
            }
        })
        .collect();
    ImageCatalog::new(cameras, images, 0).unwrap()
}

/// Deterministic points along the corridor, up to 10 m beside it and 5 m up.
pub fn random_points(n: usize) -> Vec<DVec3> {
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = || {
        state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n).map(|_| DVec3::new(next() * IMAGES as f64 * SPACING_M, next() * 20.0 - 10.0, next() * 5.0)).collect()
}

pub fn bench(c: &mut Criterion) {
    let catalog = corridor_catalog();
    let points = random_points(1000);
    let options = BackprojectOptions::default();
    let hits: usize = points.iter().map(|p| backproject_in(&catalog, *p, &options).unwrap().hits.len()).sum();
    eprintln!("backproject bench: {IMAGES} images, {:.1} hits per point (100 m range)", hits as f64 / 1000.0);
    let mut group = c.benchmark_group("backproject");
    let mut k = 0;
    group.bench_function("query_10k_images", |b| {
        b.iter(|| {
            k = (k + 1) % points.len();
            backproject_in(&catalog, points[k], &options).unwrap()
        })
    });
    group.finish();
}
