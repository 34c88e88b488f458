//! The local map's kept finest target registers exactly as the whole map does.

use glam::DVec3;

use crate::geometry::Pose;
use crate::gpu::ResolvedBackend;
use crate::odometry::LocalMap;
use crate::registration::{register_onto_finest_target, register_with_target_normals, MultiScaleConfig};

#[test]
fn registration_onto_the_kept_target_equals_the_whole_map_registration() {
    // A corridor with a floor and posts; the scan is a part of it seen 0.3 m and 2 deg off.
    let mut world = Vec::new();
    for i in 0..160 {
        for j in 0..16 {
            let (u, v) = (0.25 * f64::from(i), 0.25 * f64::from(j));
            world.push(DVec3::new(u, v - 2.0, -1.8));
            world.push(DVec3::new(u, 3.5, v - 1.8));
            world.push(DVec3::new(u, -3.5 + 0.3 * (u * 0.7).sin(), v - 1.8));
            if i % 20 == 0 {
                world.push(DVec3::new(u + 0.1 * f64::from(j % 4), 0.5 * f64::from(j / 4) - 1.0, 0.4));
            }
        }
    }
    let mut map = LocalMap::new(1.0, 20, 100.0).unwrap().with_fine_voxel(0.5);
    map.add(&world, DVec3::new(20.0, 0.0, 0.0));
    let truth = Pose::new(glam::DQuat::from_rotation_z(0.035), DVec3::new(12.3, 0.2, 0.05));
    let scan: Vec<DVec3> = world.iter().step_by(3).map(|&p| truth.inverse().transform_point(p)).collect();
    let init = Pose::new(glam::DQuat::IDENTITY, DVec3::new(12.0, 0.0, 0.0));
    let config = MultiScaleConfig { voxel_m: 0.5, outliers: None, ..MultiScaleConfig::default() };
    let (points, normals) = map.points_and_normals();
    let whole =
        register_with_target_normals(&scan, &points, &normals, init, &config, ResolvedBackend::cpu()).unwrap().result;
    let kept = register_onto_finest_target(&scan, map.fine_target().unwrap(), init, &config, ResolvedBackend::cpu())
        .unwrap()
        .result;
    assert_eq!(kept, whole);
    assert!((kept.target_from_source.translation - truth.translation).length() < 0.05, "{kept:?}");
    // With the default outlier pass too: a target that brings its normals is never cleaned.
    let with_outliers = MultiScaleConfig { voxel_m: 0.5, ..MultiScaleConfig::default() };
    let whole = register_with_target_normals(&scan, &points, &normals, init, &with_outliers, ResolvedBackend::cpu());
    let kept =
        register_onto_finest_target(&scan, map.fine_target().unwrap(), init, &with_outliers, ResolvedBackend::cpu());
    assert_eq!(kept.unwrap().result, whole.unwrap().result);
}
