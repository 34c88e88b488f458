//! Multi-scale ICP: coarse-to-fine voxel sizes, each with its own correspondence distance.

use std::time::Instant;

use glam::DVec3;

use super::multiscale_config::{MultiScaleConfig, Registration};
use super::normals::estimate_normals;
use super::outliers::{remove_outliers_with_normals, statistical_inliers};
use super::stages::{register_from_finest, seconds_since, FineCloud};
use super::voxel::{voxel_downsample_weighted, voxel_downsample_with_normals, DownsampledWithNormals};
use super::IcpMethod;
use crate::geometry::Pose;
use crate::gpu::ResolvedBackend;
use crate::{Error, Result};

/// The finest source: downsampled, cleaned of outliers with `outliers_on_source`.
fn finest_source(source_m: &[DVec3], voxel_m: f64, config: &MultiScaleConfig) -> Result<FineCloud> {
    let (points_m, counts) = voxel_downsample_weighted(source_m, None, voxel_m)?;
    let cloud = FineCloud { points_m, counts, normals: None };
    match &config.outliers {
        Some(o) if config.outliers_on_source => {
            let kept = statistical_inliers(&cloud.points_m, o)?;
            Ok(cloud.keep(&kept, None))
        }
        _ => Ok(cloud),
    }
}

/// The finest source and target: downsampled, the target (and the source with
/// `outliers_on_source`) cleaned of outliers, the target's normals for point-to-plane.
fn finest_clouds(
    source_m: &[DVec3],
    target_m: &[DVec3],
    target_normals: Option<&[Option<DVec3>]>,
    voxel_m: f64,
    config: &MultiScaleConfig,
) -> Result<(FineCloud, FineCloud)> {
    let plane = config.icp.method == IcpMethod::PointToPlane;
    let downsample = |points_m: &[DVec3]| -> Result<FineCloud> {
        let (points_m, counts) = voxel_downsample_weighted(points_m, None, voxel_m)?;
        Ok(FineCloud { points_m, counts, normals: None })
    };
    // The target's normals come out of the outlier pass when it runs (one shared k-NN pass), for a
    // point-to-point run too: the final degeneracy check reads them (`icp::summarise`).
    // Given per-point normals, the target is only downsampled (its normals count-weighted means).
    if let Some(normals) = target_normals {
        let (source, target) = rayon::join(
            || finest_source(source_m, voxel_m, config),
            || voxel_downsample_with_normals(target_m, None, normals, voxel_m),
        );
        let t = target?;
        return Ok((source?, FineCloud { points_m: t.points_m, counts: t.weights, normals: Some(t.normals) }));
    }
    let clean_target = |cloud: FineCloud| -> Result<FineCloud> {
        match (&config.outliers, plane) {
            (Some(o), _) => {
                let cleaned = remove_outliers_with_normals(&cloud.points_m, o, &config.normals)?;
                Ok(cloud.keep(&cleaned.kept_indices, Some(cleaned.normals)))
            }
            (None, true) => {
                let normals = estimate_normals(&cloud.points_m, &config.normals)?;
                Ok(FineCloud { normals: Some(normals), ..cloud })
            }
            (None, false) => Ok(cloud),
        }
    };
    let (source, target) =
        rayon::join(|| finest_source(source_m, voxel_m, config), || downsample(target_m).and_then(clean_target));
    Ok((source?, target?))
}

/// Register `source_m` onto `target_m` (raw clouds, each in its own frame) from an initial guess,
/// coarse to fine; with a GPU `backend` each stage's clouds are resident on the device and the
/// normal-equation sums are reduced there. Also reports where the time went.
pub fn register(
    source_m: &[DVec3],
    target_m: &[DVec3],
    target_from_source_init: Pose,
    config: &MultiScaleConfig,
    backend: ResolvedBackend,
) -> Result<Registration> {
    register_inner(source_m, target_m, None, target_from_source_init, config, backend)
}

/// [`register`] onto a target that brings its own per-point normals (one per point, `None` =
/// unusable; a shared orientation convention, since downsampling averages them): no neighbour
/// search and no outlier pass on the target (a caller that caches normals, like odometry's local
/// map, saves the per-call k-NN pass that dominates a large target's registration).
pub fn register_with_target_normals(
    source_m: &[DVec3],
    target_m: &[DVec3],
    target_normals: &[Option<DVec3>],
    target_from_source_init: Pose,
    config: &MultiScaleConfig,
    backend: ResolvedBackend,
) -> Result<Registration> {
    if target_normals.len() != target_m.len() {
        return Err(Error::InvalidInput(format!(
            "{} target normals for {} target points",
            target_normals.len(),
            target_m.len()
        )));
    }
    register_inner(source_m, target_m, Some(target_normals), target_from_source_init, config, backend)
}

/// A finest-stage target a caller keeps between registrations (odometry's local map): the target
/// downsampled to the finest voxel edge, each point's raw point count (`weights`: the coarser
/// stages' weights) and its normal (`None` = unusable), in voxel key order as the finest
/// downsampling would give.
pub type FinestTarget = DownsampledWithNormals;

/// [`register_with_target_normals`] from the target's finest stage as the caller keeps it: the same
/// stages and result as that function gives on the raw target whose finest downsampling is
/// `target`, without downsampling the whole target again on every call.
pub fn register_onto_finest_target(
    source_m: &[DVec3],
    target: FinestTarget,
    target_from_source_init: Pose,
    config: &MultiScaleConfig,
    backend: ResolvedBackend,
) -> Result<Registration> {
    let n = target.points_m.len();
    if source_m.is_empty() || n == 0 {
        return Err(Error::InvalidInput(format!(
            "registration needs two non-empty clouds ({} source, {n} target points)",
            source_m.len()
        )));
    }
    if target.weights.len() != n || target.normals.len() != n {
        return Err(Error::InvalidInput(format!(
            "a finest target of {n} points with {} counts and {} normals",
            target.weights.len(),
            target.normals.len()
        )));
    }
    config.validate()?;
    let started = Instant::now();
    let mut clock = started;
    let finest_voxel_m = config.voxel_m * config.scales.iter().copied().fold(f64::INFINITY, f64::min);
    let fine_source = finest_source(source_m, finest_voxel_m, config)?;
    let fine_target = FineCloud { points_m: target.points_m, counts: target.weights, normals: Some(target.normals) };
    let finest_s = seconds_since(&mut clock);
    register_from_finest(fine_source, fine_target, true, target_from_source_init, config, backend, started, finest_s)
}

fn register_inner(
    source_m: &[DVec3],
    target_m: &[DVec3],
    target_normals: Option<&[Option<DVec3>]>,
    target_from_source_init: Pose,
    config: &MultiScaleConfig,
    backend: ResolvedBackend,
) -> Result<Registration> {
    if source_m.is_empty() || target_m.is_empty() {
        return Err(Error::InvalidInput(format!(
            "registration needs two non-empty clouds ({} source, {} target points)",
            source_m.len(),
            target_m.len()
        )));
    }
    config.validate()?;
    let started = Instant::now();
    let mut clock = started;
    let finest_voxel_m = config.voxel_m * config.scales.iter().copied().fold(f64::INFINITY, f64::min);
    // The finest clouds are cut, cleaned and given normals once. Coarser stages downsample them
    // weighted by their raw point counts (the raw centroid where voxels nest, close to it elsewhere:
    // unweighted centroids of centroids once made the 2.5x stage cycle without converging), and a
    // coarse target's normals are the count-weighted mean of its fine points' normals.
    let (fine_source, fine_target) = finest_clouds(source_m, target_m, target_normals, finest_voxel_m, config)?;
    let finest_s = seconds_since(&mut clock);
    let normals_given = target_normals.is_some();
    register_from_finest(
        fine_source,
        fine_target,
        normals_given,
        target_from_source_init,
        config,
        backend,
        started,
        finest_s,
    )
}
