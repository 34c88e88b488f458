//! The stages of the multi-scale ICP from the finest clouds: each coarser stage downsampled from
//! them, every stage's target indexed (and resident on the GPU), then coarse-to-fine descent.

use std::time::Instant;

use glam::DVec3;

use super::gather::CpuSums;
use super::gpu_icp::GpuIcpStage;
use super::icp::{descend, summarise, IcpConfig};
use super::multiscale_config::{CoarseNormals, MultiScaleConfig, Registration, RegistrationTimings, StageTimings};
use super::normals::estimate_normals;
use super::sums::IterationSums;
use super::target::IcpTarget;
use super::voxel::{voxel_downsample_weighted, voxel_downsample_with_normals};
use super::IcpMethod;
use crate::geometry::Pose;
use crate::gpu::ResolvedBackend;
use crate::kernels::icp_reduce::IcpReducePipeline;
use crate::{Error, Result};

pub(super) fn seconds_since(start: &mut Instant) -> f64 {
    let now = Instant::now();
    let s = (now - *start).as_secs_f64();
    *start = now;
    s
}

/// One stage's clouds, ready for ICP.
struct Stage<'a> {
    voxel_m: f64,
    source_m: Vec<DVec3>,
    target: IcpTarget,
    gpu_icp: Option<GpuIcpStage<'a>>,
}

/// A finest-stage cloud with the raw point count of each point (the weights of the coarser stages'
/// downsampling) and, for a point-to-plane target, its normals.
pub(super) struct FineCloud {
    pub points_m: Vec<DVec3>,
    pub counts: Vec<u32>,
    pub normals: Option<Vec<Option<DVec3>>>,
}

impl FineCloud {
    /// Keep the points at `kept` (ascending indices).
    pub fn keep(self, kept: &[u32], normals: Option<Vec<Option<DVec3>>>) -> Self {
        Self {
            points_m: kept.iter().map(|&i| self.points_m[i as usize]).collect(),
            counts: kept.iter().map(|&i| self.counts[i as usize]).collect(),
            normals,
        }
    }
}

/// Register from the finest clouds (`normals_given`: the target's normals came from the caller, so
/// coarser stages always average them), coarse to fine; `started` is when the registration began
/// and `finest_s` what making the finest clouds took.
#[allow(clippy::too_many_arguments, reason = "the registration's inputs plus its clock")]
pub(super) fn register_from_finest(
    fine_source: FineCloud,
    fine_target: FineCloud,
    normals_given: bool,
    target_from_source_init: Pose,
    config: &MultiScaleConfig,
    backend: ResolvedBackend,
    started: Instant,
    finest_s: f64,
) -> Result<Registration> {
    let gpu = backend.kernel_device();
    let pipeline = gpu.map(IcpReducePipeline::new).transpose()?;
    let mut clock = Instant::now();
    let finest_voxel_m = config.voxel_m * config.scales.iter().copied().fold(f64::INFINITY, f64::min);
    let plane = config.icp.method == IcpMethod::PointToPlane;
    let (mut fine_source, mut fine_target) = (fine_source, fine_target);
    let mut stages = Vec::with_capacity(config.scales.len());
    let mut stage_timings = Vec::with_capacity(config.scales.len());
    for (k, &scale) in config.scales.iter().enumerate() {
        let voxel_m = config.voxel_m * scale;
        let finest = voxel_m == finest_voxel_m;
        // Every stage reads the finest clouds: the last one takes them.
        let last_use = k + 1 == config.scales.len();
        // A target without normals (`None`) gets an empty list: IcpTarget reads that as "none".
        let (source, (target, normals)) = if finest && last_use {
            (
                std::mem::take(&mut fine_source.points_m),
                (std::mem::take(&mut fine_target.points_m), fine_target.normals.take().unwrap_or_default()),
            )
        } else if finest {
            (
                fine_source.points_m.clone(),
                (fine_target.points_m.clone(), fine_target.normals.clone().unwrap_or_default()),
            )
        } else {
            let (s, t) = rayon::join(
                || voxel_downsample_weighted(&fine_source.points_m, Some(&fine_source.counts), voxel_m),
                || match fine_target.normals.as_ref().filter(|_| plane) {
                    Some(_) if !normals_given && config.coarse_normals == CoarseNormals::Estimated => {
                        let (points_m, _) =
                            voxel_downsample_weighted(&fine_target.points_m, Some(&fine_target.counts), voxel_m)?;
                        let normals = estimate_normals(&points_m, &config.normals)?;
                        Ok((points_m, normals))
                    }
                    Some(n) => {
                        voxel_downsample_with_normals(&fine_target.points_m, Some(&fine_target.counts), n, voxel_m)
                            .map(|d| (d.points_m, d.normals))
                    }
                    None => voxel_downsample_weighted(&fine_target.points_m, Some(&fine_target.counts), voxel_m)
                        .map(|d| (d.0, Vec::new())),
                },
            );
            (s?.0, t?)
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
        let per_voxel = if finest { config.correspondence_per_voxel } else { config.coarse_correspondence_per_voxel };
        let indexed = IcpTarget::new(target, normals, per_voxel * voxel_m)?;
        let gpu_icp = match (gpu, &pipeline) {
            (Some(ctx), Some(p)) => Some(GpuIcpStage::new(ctx, p, &source, &indexed)?),
            _ => None,
        };
        let index_s = seconds_since(&mut clock);
        stages.push(Stage { voxel_m, source_m: source, target: indexed, gpu_icp });
        stage_timings.push(StageTimings { voxel_m, downsample_s, index_s, icp_s: 0.0, iterations: 0 });
    }
    let preprocess_s = started.elapsed().as_secs_f64();
    let icp_started = clock;
    let mut pose = target_from_source_init;
    let mut total_iterations = 0;
    let last_stage = stages.len() - 1;
    let mut result = None;
    for (k, stage) in stages.iter().enumerate() {
        let cpu = CpuSums::new(&stage.source_m, &stage.target, config.icp.reuse_certified_correspondences);
        let backend: &dyn IterationSums = match &stage.gpu_icp {
            Some(g) => g,
            None => &cpu,
        };
        let stage_config = if k == last_stage {
            config.icp
        } else {
            IcpConfig {
                convergence_translation_m: config.coarse_convergence_per_voxel * stage.voxel_m,
                convergence_rotation_rad: config.coarse_convergence_rotation_rad,
                ..config.icp
            }
        };
        let descent = descend(&stage.source_m, &stage.target, backend, pose, &stage_config)?;
        pose = descent.target_from_source;
        total_iterations += descent.iterations;
        if k == last_stage {
            result = Some(summarise(&stage.source_m, &stage.target, backend, &descent, &stage_config)?);
        }
        let timing = &mut stage_timings[k];
        timing.icp_s = seconds_since(&mut clock);
        timing.iterations = descent.iterations;
        tracing::debug!(voxel_m = timing.voxel_m, iterations = descent.iterations, ?timing, "ICP stage");
    }
    let icp_s = icp_started.elapsed().as_secs_f64();
    let mut result = result.ok_or_else(|| Error::InvalidInput("no registration stage ran".into()))?;
    result.iterations = total_iterations;
    let timings = RegistrationTimings { preprocess_s, icp_s, finest_s, stages: stage_timings };
    tracing::debug!(?timings, "registration timings");
    Ok(Registration { result, timings })
}
