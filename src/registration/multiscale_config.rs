//! Options and outcome of the multi-scale ICP: stage schedule, reach, normals, timings.

use serde::Serialize;

use super::icp::IcpConfig;
use super::normals::NormalConfig;
use super::outliers::OutlierConfig;
use super::RegistrationResult;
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

/// Options of [`register`](super::register).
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
