//! Multi-scale ICP: coarse-to-fine voxel sizes, each with its own correspondence distance.

use glam::DVec3;

use super::gpu_nn::GpuVoxelHash;
use super::icp::{icp, icp_with, IcpConfig, IcpTarget};
use super::normals::{estimate_normals, NormalConfig};
use super::outliers::{remove_statistical_outliers, OutlierConfig};
use super::voxel::voxel_downsample;
use super::RegistrationResult;
use crate::geometry::Pose;
use crate::gpu::GpuContext;
use crate::{Error, Result};

/// Options of [`register`].
#[derive(Debug, Clone, PartialEq)]
pub struct MultiScaleConfig {
    /// Base voxel edge, metres; stage `k` downsamples at `voxel_m * scales[k]`.
    pub voxel_m: f64,
    /// Scale factors, coarse to fine (KISS-ICP-style 2.5, 1.5, 1.0).
    pub scales: Vec<f64>,
    /// Stage correspondence distance = this times the stage's voxel edge.
    pub correspondence_per_voxel: f64,
    /// ICP options shared by every stage.
    pub icp: IcpConfig,
    /// Target normal estimation.
    pub normals: NormalConfig,
    /// Statistical outlier removal on both clouds after downsampling; None = off.
    pub outliers: Option<OutlierConfig>,
}

impl Default for MultiScaleConfig {
    fn default() -> Self {
        Self {
            voxel_m: 0.25,
            scales: vec![2.5, 1.5, 1.0],
            correspondence_per_voxel: 3.0,
            icp: IcpConfig::default(),
            normals: NormalConfig::default(),
            outliers: Some(OutlierConfig::default()),
        }
    }
}

fn prepare(points_m: &[DVec3], voxel_m: f64, outliers: Option<&OutlierConfig>) -> Result<Vec<DVec3>> {
    let down = voxel_downsample(points_m, voxel_m)?;
    match outliers {
        Some(o) => remove_statistical_outliers(&down, o),
        None => Ok(down),
    }
}

/// Register `source_m` onto `target_m` (raw clouds, each in its own frame) from an initial guess,
/// nearest neighbours on the CPU.
pub fn register(
    source_m: &[DVec3],
    target_m: &[DVec3],
    target_from_source_init: Pose,
    config: &MultiScaleConfig,
) -> Result<RegistrationResult> {
    register_on(source_m, target_m, target_from_source_init, config, None)
}

/// [`register`] with the nearest neighbours on `gpu` when given (target tables resident per stage).
pub fn register_on(
    source_m: &[DVec3],
    target_m: &[DVec3],
    target_from_source_init: Pose,
    config: &MultiScaleConfig,
    gpu: Option<&GpuContext>,
) -> Result<RegistrationResult> {
    if source_m.is_empty() || target_m.is_empty() {
        return Err(Error::InvalidInput(format!(
            "registration needs two non-empty clouds ({} source, {} target points)",
            source_m.len(),
            target_m.len()
        )));
    }
    if config.scales.is_empty() || config.scales.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
        return Err(Error::InvalidInput(format!("scales must be positive and finite, got {:?}", config.scales)));
    }
    let mut pose = target_from_source_init;
    let mut total_iterations = 0;
    let mut last = None;
    for &scale in &config.scales {
        let voxel_m = config.voxel_m * scale;
        let target = prepare(target_m, voxel_m, config.outliers.as_ref())?;
        let source = prepare(source_m, voxel_m, config.outliers.as_ref())?;
        let needed = config.icp.min_correspondences.max(config.normals.k_neighbours);
        if target.len() < needed || source.len() < needed {
            return Err(Error::Degenerate(format!(
                "{} source and {} target points after {voxel_m} m voxels (need {needed})",
                source.len(),
                target.len()
            )));
        }
        let normals = estimate_normals(&target, &config.normals)?;
        let indexed = IcpTarget::new(target, normals, config.correspondence_per_voxel * voxel_m)?;
        let result = match gpu {
            Some(ctx) => {
                let nn = GpuVoxelHash::new(ctx, indexed.points_m(), indexed.max_correspondence_m())?;
                icp_with(&source, &indexed, &nn, pose, &config.icp)?
            }
            None => icp(&source, &indexed, pose, &config.icp)?,
        };
        tracing::debug!(voxel_m, iterations = result.iterations, rmse_m = result.inlier_rmse_m, "ICP stage");
        pose = result.target_from_source;
        total_iterations += result.iterations;
        last = Some(result);
    }
    let mut result = last.ok_or_else(|| Error::InvalidInput("no registration stage ran".into()))?;
    result.iterations = total_iterations;
    Ok(result)
}
