//! Multi-scale ICP of a scan onto the local map from the map's kept finest target: the stages of
//! `registration::register_with_target_normals` on the CPU (same clouds, same order, same result)
//! without downsampling the whole map to the finest voxel for every scan.

use glam::DVec3;

use super::fine_target::FineTarget;
use crate::geometry::Pose;
use crate::registration::{
    descend, summarise, voxel_downsample_weighted, voxel_downsample_with_normals, CpuSums, IcpConfig, IcpMethod,
    IcpTarget, IterationSums, MultiScaleConfig, RegistrationResult,
};
use crate::{Error, Result};

/// Register `source_m` (raw or downsampled scan points) onto the map whose finest target is
/// `fine_target`, from `target_from_source_init`, coarse to fine as `config` says (its `outliers`
/// must be off: the map's points keep their cached normals and are not cleaned).
pub fn register_to_fine_target(
    source_m: &[DVec3],
    mut fine_target: FineTarget,
    target_from_source_init: Pose,
    config: &MultiScaleConfig,
) -> Result<RegistrationResult> {
    if source_m.is_empty() || fine_target.points_m.is_empty() {
        return Err(Error::InvalidInput(format!(
            "registration needs two non-empty clouds ({} source, {} target points)",
            source_m.len(),
            fine_target.points_m.len()
        )));
    }
    if config.outliers.is_some() || config.outliers_on_source {
        return Err(Error::InvalidInput("registration onto the local map runs without outlier removal".into()));
    }
    config.validate()?;
    let finest_voxel_m = config.voxel_m * config.scales.iter().copied().fold(f64::INFINITY, f64::min);
    let (mut fine_source, source_counts) = voxel_downsample_weighted(source_m, None, finest_voxel_m)?;
    let plane = config.icp.method == IcpMethod::PointToPlane;
    let mut pose = target_from_source_init;
    let mut total_iterations = 0;
    let last_stage = config.scales.len() - 1;
    for (k, &scale) in config.scales.iter().enumerate() {
        let voxel_m = config.voxel_m * scale;
        let finest = voxel_m == finest_voxel_m;
        let (source, (target, normals)) = if finest && k == last_stage {
            // The last stage: the fine clouds are not needed after it.
            (
                std::mem::take(&mut fine_source),
                (std::mem::take(&mut fine_target.points_m), std::mem::take(&mut fine_target.normals)),
            )
        } else if finest {
            (fine_source.clone(), (fine_target.points_m.clone(), fine_target.normals.clone()))
        } else {
            let t = &fine_target;
            let (s, t) = rayon::join(
                || voxel_downsample_weighted(&fine_source, Some(&source_counts), voxel_m),
                || {
                    if plane {
                        voxel_downsample_with_normals(&t.points_m, Some(&t.counts), &t.normals, voxel_m)
                            .map(|d| (d.points_m, d.normals))
                    } else {
                        voxel_downsample_weighted(&t.points_m, Some(&t.counts), voxel_m).map(|d| (d.0, Vec::new()))
                    }
                },
            );
            (s?.0, t?)
        };
        // (The same size floor and reach as `register_with_target_normals`.)
        let needed = config.icp.min_correspondences.max(if plane { config.normals.k_neighbours } else { 3 });
        let (n_source, n_target) = (source.len(), target.len());
        if n_source.min(n_target) < needed {
            let message =
                format!("{n_source} source and {n_target} target points after {voxel_m} m voxels (need {needed})");
            return Err(Error::Degenerate(message));
        }
        let reach_m = voxel_m
            * match finest {
                true => config.correspondence_per_voxel,
                false => config.coarse_correspondence_per_voxel,
            };
        let target = IcpTarget::new(target, normals, reach_m)?;
        let cpu = CpuSums::new(&source, &target, config.icp.reuse_certified_correspondences);
        let backend: &dyn IterationSums = &cpu;
        let stage_config = if k == last_stage {
            config.icp
        } else {
            IcpConfig {
                convergence_translation_m: config.coarse_convergence_per_voxel * voxel_m,
                convergence_rotation_rad: config.coarse_convergence_rotation_rad,
                ..config.icp
            }
        };
        let descent = descend(&source, &target, backend, pose, &stage_config)?;
        pose = descent.target_from_source;
        total_iterations += descent.iterations;
        if k == last_stage {
            let mut result = summarise(&source, &target, backend, &descent, &stage_config)?;
            result.iterations = total_iterations;
            return Ok(result);
        }
    }
    Err(Error::InvalidInput("no registration stage ran".into()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gpu::ResolvedBackend;
    use crate::odometry::LocalMap;
    use crate::registration::register_with_target_normals;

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
        let whole = register_with_target_normals(&scan, &points, &normals, init, &config, ResolvedBackend::cpu())
            .unwrap()
            .result;
        let kept = register_to_fine_target(&scan, map.fine_target().unwrap(), init, &config).unwrap();
        assert_eq!(kept, whole);
        assert!((kept.target_from_source.translation - truth.translation).length() < 0.05, "{kept:?}");
        let with_outliers = MultiScaleConfig { voxel_m: 0.5, ..MultiScaleConfig::default() };
        assert!(register_to_fine_target(&scan, map.fine_target().unwrap(), init, &with_outliers).is_err());
    }
}
