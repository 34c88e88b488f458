//! Multi-scale ICP: coarse-to-fine voxel sizes, each with its own correspondence distance.

use std::time::Instant;

use glam::DVec3;
use serde::Serialize;

use super::gather::CpuSums;
use super::gpu_icp::GpuIcpStage;
use super::icp::{descend, summarise, IcpConfig};
use super::normals::{estimate_normals, NormalConfig};
use super::outliers::{remove_outliers_with_normals, statistical_inliers, OutlierConfig};
use super::sums::IterationSums;
use super::target::IcpTarget;
use super::voxel::{voxel_downsample_weighted, voxel_downsample_with_normals};
use super::{IcpMethod, RegistrationResult};
use crate::geometry::Pose;
use crate::gpu::ResolvedBackend;
use crate::kernels::icp_reduce::IcpReducePipeline;
use crate::{Error, Result};

/// Default reach of the coarse stages, in multiples of their voxel edge, with normals estimated per
/// stage: on the koide pair (benches/registration_basin.py --dense) 3 converged from 112 of 117
/// starts, 5 from 94 (5 was best, 100, with normals averaged from the finest stage).
pub const COARSE_CORRESPONDENCE_PER_VOXEL: f64 = 3.0;

/// Where a coarser stage's target normals come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CoarseNormals {
    /// k-NN PCA on the stage's own downsampled target (as Open3D's multi-scale ICP does): a
    /// coarse voxel's normal then describes the coarse surface the stage aligns to.
    #[default]
    Estimated,
    /// The count-weighted mean of the finest stage's normals in the voxel (no neighbour search; what
    /// a target with caller-given normals always uses).
    Averaged,
}

/// Options of [`register`].
#[derive(Debug, Clone, PartialEq)]
pub struct MultiScaleConfig {
    /// Base voxel edge, metres; stage `k` downsamples at `voxel_m * scales[k]`.
    pub voxel_m: f64,
    /// Scale factors, coarse to fine (KISS-ICP-style 2.5, 1.5, 1.0).
    pub scales: Vec<f64>,
    /// Final stage's correspondence distance = this times its voxel edge.
    pub correspondence_per_voxel: f64,
    /// Every coarser stage's correspondence distance, in multiples of that stage's voxel edge: a
    /// coarse stage only seeds the next one, and a wider reach there widens the basin (large yaw
    /// starts) without loosening the final stage's correspondences.
    pub coarse_correspondence_per_voxel: f64,
    /// ICP options shared by every stage (the last stage's convergence thresholds as given).
    pub icp: IcpConfig,
    /// Every stage but the last stops once its step moves the source centroid less than this
    /// fraction of the stage's voxel edge (a coarse stage only seeds the next one, whose
    /// correspondence distance is several of its own voxels)...
    pub coarse_convergence_per_voxel: f64,
    /// ...and rotates less than this, radians (a coarse stage only seeds the next one).
    pub coarse_convergence_rotation_rad: f64,
    /// Target normal estimation (point-to-plane only).
    pub normals: NormalConfig,
    /// How a coarser stage's target gets its normals when the caller gave none.
    pub coarse_normals: CoarseNormals,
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
            coarse_correspondence_per_voxel: COARSE_CORRESPONDENCE_PER_VOXEL,
            icp: IcpConfig::default(),
            coarse_convergence_per_voxel: 0.01,
            coarse_convergence_rotation_rad: 1e-3,
            normals: NormalConfig::default(),
            coarse_normals: CoarseNormals::Estimated,
            outliers: Some(OutlierConfig::default()),
            outliers_on_source: false,
        }
    }
}

impl MultiScaleConfig {
    /// Every option in its valid range (an invalid one is an error before any work, never a NaN).
    pub fn validate(&self) -> Result<()> {
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::InvalidInput(format!("{name} must be positive and finite, got {v}")))
            }
        };
        positive("voxel edge (m)", self.voxel_m)?;
        positive("correspondence distance per voxel", self.correspondence_per_voxel)?;
        positive("coarse correspondence distance per voxel", self.coarse_correspondence_per_voxel)?;
        if self.scales.is_empty() {
            return Err(Error::InvalidInput("at least one scale is needed".into()));
        }
        self.scales.iter().try_for_each(|&s| positive("scale factor", s))?;
        if let Some(o) = &self.outliers {
            positive("outlier std ratio", o.std_ratio)?;
        }
        self.icp.validate()
    }
}

/// Wall-clock seconds spent on one stage.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StageTimings {
    /// The stage's voxel edge, metres.
    pub voxel_m: f64,
    /// Downsampling the finest clouds to this stage's voxels, target normals averaged along (0 at
    /// the finest stage, which reuses the finest clouds).
    pub downsample_s: f64,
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
    /// The finest clouds: both raw clouds downsampled, the target cleaned of outliers and given its
    /// normals (one parallel pass per cloud).
    pub finest_s: f64,
    /// Per stage, coarse to fine.
    pub stages: Vec<StageTimings>,
}

/// A registration with its timings.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Registration {
    /// The outcome.
    pub result: RegistrationResult,
    /// Where the time went.
    pub timings: RegistrationTimings,
}

fn seconds_since(start: &mut Instant) -> f64 {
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
struct FineCloud {
    points_m: Vec<DVec3>,
    counts: Vec<u32>,
    normals: Option<Vec<Option<DVec3>>>,
}

impl FineCloud {
    /// Keep the points at `kept` (ascending indices).
    fn keep(self, kept: &[u32], normals: Option<Vec<Option<DVec3>>>) -> Self {
        Self {
            points_m: kept.iter().map(|&i| self.points_m[i as usize]).collect(),
            counts: kept.iter().map(|&i| self.counts[i as usize]).collect(),
            normals,
        }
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
    let clean_source = |cloud: FineCloud| -> Result<FineCloud> {
        match &config.outliers {
            Some(o) if config.outliers_on_source => {
                let kept = statistical_inliers(&cloud.points_m, o)?;
                Ok(cloud.keep(&kept, None))
            }
            _ => Ok(cloud),
        }
    };
    // The target's normals come out of the outlier pass when it runs (one shared k-NN pass), for a
    // point-to-point run too: the final degeneracy check reads them (`icp::summarise`).
    // Given per-point normals, the target is only downsampled (its normals count-weighted means).
    if let Some(normals) = target_normals {
        let (source, target) = rayon::join(
            || downsample(source_m).and_then(clean_source),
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
        rayon::join(|| downsample(source_m).and_then(clean_source), || downsample(target_m).and_then(clean_target));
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

fn register_inner(
    source_m: &[DVec3],
    target_m: &[DVec3],
    target_normals: Option<&[Option<DVec3>]>,
    target_from_source_init: Pose,
    config: &MultiScaleConfig,
    backend: ResolvedBackend,
) -> Result<Registration> {
    let gpu = backend.kernel_device();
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
    let pipeline = gpu.map(IcpReducePipeline::new).transpose()?;
    let finest_voxel_m = config.voxel_m * config.scales.iter().copied().fold(f64::INFINITY, f64::min);
    // The finest clouds are cut, cleaned and given normals once. Coarser stages downsample them
    // weighted by their raw point counts (the raw centroid where voxels nest, close to it elsewhere:
    // unweighted centroids of centroids once made the 2.5x stage cycle without converging), and a
    // coarse target's normals are the count-weighted mean of its fine points' normals.
    let (fine_source, fine_target) = finest_clouds(source_m, target_m, target_normals, finest_voxel_m, config)?;
    let plane = config.icp.method == IcpMethod::PointToPlane;
    let finest_s = seconds_since(&mut clock);
    let mut stages = Vec::with_capacity(config.scales.len());
    let mut stage_timings = Vec::with_capacity(config.scales.len());
    for &scale in &config.scales {
        let voxel_m = config.voxel_m * scale;
        let finest = voxel_m == finest_voxel_m;
        // A target without normals (`None`) gets an empty list: IcpTarget reads that as "none".
        let (source, (target, normals)) = if finest {
            (
                fine_source.points_m.clone(),
                (fine_target.points_m.clone(), fine_target.normals.clone().unwrap_or_default()),
            )
        } else {
            let (s, t) = rayon::join(
                || voxel_downsample_weighted(&fine_source.points_m, Some(&fine_source.counts), voxel_m),
                || match fine_target.normals.as_ref().filter(|_| plane) {
                    Some(_) if target_normals.is_none() && config.coarse_normals == CoarseNormals::Estimated => {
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
