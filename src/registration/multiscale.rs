//! Multi-scale ICP: coarse-to-fine voxel sizes, each with its own correspondence distance.

use std::borrow::Cow;
use std::time::Instant;

use glam::DVec3;
use serde::Serialize;

use super::gpu_icp::GpuIcpStage;
use super::icp::{descend, summarise, CpuSums, IcpConfig, IcpTarget, IterationSums};
use super::normals::{estimate_normals, NormalConfig};
use super::outliers::{remove_outliers_with_normals, remove_statistical_outliers, OutlierConfig};
use super::voxel::voxel_downsample_weighted;
use super::voxel_hash::VoxelHashGrid;
use super::{IcpMethod, RegistrationResult};
use crate::geometry::Pose;
use crate::gpu::GpuContext;
use crate::kernels::icp_reduce::IcpReducePipeline;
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
    /// ICP options shared by every stage (the last stage's convergence thresholds as given).
    pub icp: IcpConfig,
    /// Every stage but the last stops once its step moves the source centroid less than this, metres...
    pub coarse_convergence_translation_m: f64,
    /// ...and rotates less than this, radians (a coarse stage only seeds the next one).
    pub coarse_convergence_rotation_rad: f64,
    /// Target normal estimation (point-to-plane only).
    pub normals: NormalConfig,
    /// Statistical outlier removal after the finest downsampling (target; source too with
    /// `outliers_on_source`); None = off.
    pub outliers: Option<OutlierConfig>,
    /// Also clean the source cloud (off by default: an isolated source point finds no target
    /// within the correspondence distance and drops out of ICP anyway, so the pass only costs time;
    /// the target is cleaned because its outliers would get correspondences and bad normals).
    pub outliers_on_source: bool,
}

impl Default for MultiScaleConfig {
    fn default() -> Self {
        Self {
            voxel_m: 0.25,
            scales: vec![2.5, 1.5, 1.0],
            correspondence_per_voxel: 3.0,
            icp: IcpConfig::default(),
            coarse_convergence_translation_m: 1e-3,
            coarse_convergence_rotation_rad: 1e-3,
            normals: NormalConfig::default(),
            outliers: Some(OutlierConfig::default()),
            outliers_on_source: false,
        }
    }
}

/// Wall-clock seconds spent on one stage.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StageTimings {
    /// The stage's voxel edge, metres.
    pub voxel_m: f64,
    /// Downsampling both raw clouds (0 at the finest stage, which reuses the finest clouds).
    pub downsample_s: f64,
    /// Target normals (0 for point-to-point and at the finest stage, whose normals are computed with
    /// the outliers; a coarse stage looks up the finest normals).
    pub normals_s: f64,
    /// Building the target's voxel hash (and uploading it, on the GPU).
    pub index_s: f64,
    /// The ICP iterations.
    pub icp_s: f64,
    /// ICP iterations run.
    pub iterations: usize,
}

/// Where the time of a registration went, seconds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RegistrationTimings {
    /// Everything before the first ICP iteration.
    pub preprocess_s: f64,
    /// All stages' ICP iterations plus the final fitness / degeneracy pass.
    pub icp_s: f64,
    /// Finest downsampling of both raw clouds.
    pub finest_downsample_s: f64,
    /// Statistical outlier removal of the finest clouds (with the finest target normals, when shared).
    pub outliers_s: f64,
    /// Per stage, coarse to fine.
    pub stages: Vec<StageTimings>,
}

/// A registration with its timings.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TimedRegistration {
    /// The outcome.
    pub result: RegistrationResult,
    /// Where the time went.
    pub timings: RegistrationTimings,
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

/// [`register`] with the ICP iterations on `gpu` when given (both clouds resident per stage, the
/// normal-equation sums reduced on the device).
pub fn register_on(
    source_m: &[DVec3],
    target_m: &[DVec3],
    target_from_source_init: Pose,
    config: &MultiScaleConfig,
    gpu: Option<&GpuContext>,
) -> Result<RegistrationResult> {
    Ok(register_timed(source_m, target_m, target_from_source_init, config, gpu)?.result)
}

fn seconds_since(start: &mut Instant) -> f64 {
    let now = Instant::now();
    let s = (now - *start).as_secs_f64();
    *start = now;
    s
}

/// One stage's clouds, ready for ICP.
struct Stage<'a> {
    source_m: Vec<DVec3>,
    target: IcpTarget,
    gpu_icp: Option<GpuIcpStage<'a>>,
}

/// A coarse stage's target normals: each point takes the normal of the nearest finest-stage target
/// point within the stage's voxel edge (None when there is none). One voxel-hash query per point
/// instead of a k-NN search and a PCA; a coarse stage only seeds the next one, and the finest
/// normals are the ones the result rests on.
fn normals_from_finest(
    coarse_m: &[DVec3],
    fine_m: &[DVec3],
    fine_normals: &[Option<DVec3>],
    voxel_m: f64,
) -> Result<Vec<Option<DVec3>>> {
    let grid = VoxelHashGrid::new(fine_m, voxel_m)?;
    Ok(grid
        .nearest_all(coarse_m)
        .into_iter()
        .map(|hit| hit.and_then(|h| fine_normals.get(h.index as usize).copied().flatten()))
        .collect())
}

/// [`register_on`], also reporting where the time went.
pub fn register_timed(
    source_m: &[DVec3],
    target_m: &[DVec3],
    target_from_source_init: Pose,
    config: &MultiScaleConfig,
    gpu: Option<&GpuContext>,
) -> Result<TimedRegistration> {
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
    let started = Instant::now();
    let mut clock = started;
    let pipeline = gpu.map(IcpReducePipeline::new).transpose()?;
    // The finest clouds are cut (and the target cleaned of outliers) once. Coarser stages downsample the
    // finest centroids weighted by their raw point counts (the raw centroid where voxels nest, close to
    // it elsewhere): unweighted centroids of centroids once made the 2.5x stage cycle without converging.
    let finest_voxel_m = config.voxel_m * config.scales.iter().copied().fold(f64::INFINITY, f64::min);
    let (fine_source, fine_target) = rayon::join(
        || voxel_downsample_weighted(source_m, None, finest_voxel_m),
        || voxel_downsample_weighted(target_m, None, finest_voxel_m),
    );
    // The finest clouds with their raw point counts seed the coarser stages; the cleaned finest clouds
    // borrow them where no outlier pass ran.
    let ((seed_source, source_counts), (seed_target, target_counts)) = (fine_source?, fine_target?);
    let finest_downsample_s = seconds_since(&mut clock);
    let plane = config.icp.method == IcpMethod::PointToPlane;
    // The finest target's normals come out of the outlier pass when both run (one shared k-NN pass).
    let mut fine_normals = None;
    let (fine_source, fine_target): (Cow<[DVec3]>, Cow<[DVec3]>) = match &config.outliers {
        Some(o) => {
            let (s, t) = rayon::join(
                || -> Result<Cow<[DVec3]>> {
                    if config.outliers_on_source {
                        Ok(Cow::Owned(remove_statistical_outliers(&seed_source, o)?))
                    } else {
                        Ok(Cow::Borrowed(&seed_source))
                    }
                },
                || -> Result<Cow<[DVec3]>> {
                    if !plane {
                        return Ok(Cow::Owned(remove_statistical_outliers(&seed_target, o)?));
                    }
                    let (kept, normals) = remove_outliers_with_normals(&seed_target, o, &config.normals)?;
                    fine_normals = Some(normals);
                    Ok(Cow::Owned(kept))
                },
            );
            (s?, t?)
        }
        None => (Cow::Borrowed(seed_source.as_slice()), Cow::Borrowed(seed_target.as_slice())),
    };
    if plane && fine_normals.is_none() {
        fine_normals = Some(estimate_normals(&fine_target, &config.normals)?);
    }
    let outliers_s = seconds_since(&mut clock);
    let mut stages = Vec::with_capacity(config.scales.len());
    let mut stage_timings = Vec::with_capacity(config.scales.len());
    for &scale in &config.scales {
        let voxel_m = config.voxel_m * scale;
        let finest = voxel_m == finest_voxel_m;
        let (source, target) = if finest {
            (fine_source.to_vec(), fine_target.to_vec())
        } else {
            let (s, t) = rayon::join(
                || voxel_downsample_weighted(&seed_source, Some(&source_counts), voxel_m),
                || voxel_downsample_weighted(&seed_target, Some(&target_counts), voxel_m),
            );
            (s?.0, t?.0)
        };
        let downsample_s = seconds_since(&mut clock);
        let needed = config.icp.min_correspondences.max(if plane { config.normals.k_neighbours } else { 3 });
        if target.len() < needed || source.len() < needed {
            return Err(Error::Degenerate(format!(
                "{} source and {} target points after {voxel_m} m voxels (need {needed})",
                source.len(),
                target.len()
            )));
        }
        let normals = match (&fine_normals, plane) {
            (Some(n), true) if finest => n.clone(),
            (Some(n), true) => normals_from_finest(&target, &fine_target, n, voxel_m)?,
            (None, true) => estimate_normals(&target, &config.normals)?,
            (_, false) => Vec::new(),
        };
        let normals_s = seconds_since(&mut clock);
        let indexed = IcpTarget::new(target, normals, config.correspondence_per_voxel * voxel_m)?;
        let gpu_icp = match (gpu, &pipeline) {
            (Some(ctx), Some(p)) => Some(GpuIcpStage::new(ctx, p, &source, &indexed)?),
            _ => None,
        };
        let index_s = seconds_since(&mut clock);
        stages.push(Stage { source_m: source, target: indexed, gpu_icp });
        stage_timings.push(StageTimings { voxel_m, downsample_s, normals_s, index_s, icp_s: 0.0, iterations: 0 });
    }
    let preprocess_s = started.elapsed().as_secs_f64();
    let icp_started = clock;
    let mut pose = target_from_source_init;
    let mut total_iterations = 0;
    let last_stage = stages.len() - 1;
    let mut result = None;
    for (k, stage) in stages.iter().enumerate() {
        let cpu = CpuSums { source_m: &stage.source_m, target: &stage.target, nn: stage.target.grid() };
        let backend: &dyn IterationSums = match &stage.gpu_icp {
            Some(g) => g,
            None => &cpu,
        };
        let stage_config = if k == last_stage {
            config.icp
        } else {
            IcpConfig {
                convergence_translation_m: config.coarse_convergence_translation_m,
                convergence_rotation_rad: config.coarse_convergence_rotation_rad,
                ..config.icp
            }
        };
        let descent = descend(&stage.source_m, &stage.target, backend, pose, &stage_config)?;
        pose = descent.target_from_source;
        total_iterations += descent.iterations;
        if k == last_stage {
            result = Some(summarise(&stage.source_m, backend, &descent, &stage_config)?);
        }
        let timing = &mut stage_timings[k];
        timing.icp_s = seconds_since(&mut clock);
        timing.iterations = descent.iterations;
        tracing::debug!(voxel_m = timing.voxel_m, iterations = descent.iterations, ?timing, "ICP stage");
    }
    let icp_s = icp_started.elapsed().as_secs_f64();
    let mut result = result.ok_or_else(|| Error::InvalidInput("no registration stage ran".into()))?;
    result.iterations = total_iterations;
    let timings = RegistrationTimings { preprocess_s, icp_s, finest_downsample_s, outliers_s, stages: stage_timings };
    tracing::debug!(?timings, "registration timings");
    Ok(TimedRegistration { result, timings })
}
