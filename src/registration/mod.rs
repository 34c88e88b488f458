//! Scan registration: voxel grid, outlier removal, normals, voxel-hash nearest neighbours and
//! multi-scale ICP (kept KISS-ICP sized).

mod correspondence_cache;
mod gather;
mod gpu_icp;
mod icp;
mod multiscale;
mod multiscale_config;
mod normals;
mod outliers;
mod stages;
mod sums;
mod target;
mod voxel;
mod voxel_hash;

use serde::Serialize;

pub use icp::{icp, IcpConfig, IcpMethod};
pub use multiscale::{register, register_onto_finest_target, register_with_target_normals, FinestTarget};
pub use multiscale_config::{
    CoarseNormals, MultiScaleConfig, Registration, RegistrationTimings, StageTimings, COARSE_CORRESPONDENCE_PER_VOXEL,
};
pub use normals::{estimate_normals, normal_from_neighbours, NormalConfig};
pub use outliers::{remove_outliers_with_normals, remove_statistical_outliers, CleanedWithNormals, OutlierConfig};
pub use target::IcpTarget;
pub use voxel::{voxel_downsample, voxel_downsample_weighted, voxel_downsample_with_normals, voxel_key};
pub use voxel_hash::VoxelHashGrid;

use crate::geometry::Pose;

/// The outcome of a registration.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RegistrationResult {
    /// Maps source points into the target frame.
    pub target_from_source: Pose,
    /// Fraction of (downsampled) source points with a correspondence at the final pose.
    pub fitness: f64,
    /// RMS point-to-point distance of those correspondences, metres (0 when there are none).
    pub inlier_rmse_m: f64,
    /// ICP iterations run (summed over scales for a multi-scale run).
    pub iterations: usize,
    /// Correspondences at the final pose.
    pub correspondences: usize,
    /// True when the last scale's step fell below both convergence thresholds.
    pub converged: bool,
    /// Smallest eigenvalue of `J^T J` at the final pose (twist about the source centroid: rad, m).
    pub degeneracy_min_eigenvalue: f64,
    /// `min / max` eigenvalue of the translation block of the point-to-plane information
    /// `sum n n^T` (1 = every direction equally constrained, 0 = one is free); from the same
    /// correspondences as the metric's own information for point-to-point when normals exist.
    pub translation_condition: f64,
    /// Unit direction of translation least constrained by the geometry (the corridor's axis when
    /// degenerate).
    pub weakest_translation_axis: glam::DVec3,
    /// True when either eigenvalue ratio is below its configured floor (`IcpConfig`).
    pub degenerate: bool,
    /// The metric actually used by the last scale (point-to-plane may have fallen back).
    pub method_used: IcpMethod,
}
