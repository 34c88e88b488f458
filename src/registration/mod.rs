//! Scan registration: voxel grid, outlier removal, normals, voxel-hash nearest neighbours and
//! multi-scale ICP (kept KISS-ICP sized).

mod correspondence_cache;
mod gather;
pub mod gpu_icp;
pub mod gpu_nn;
pub mod icp;
pub mod multiscale;
pub mod normals;
pub mod outliers;
mod sums;
pub mod voxel;
pub mod voxel_hash;

use glam::{DMat3, DVec3};
use serde::Serialize;

pub use icp::{icp, icp_with, IcpConfig, IcpMethod, IcpTarget};
pub use multiscale::{
    register, register_on, register_timed, MultiScaleConfig, RegistrationTimings, StageTimings, TimedRegistration,
};
pub use normals::{estimate_normals, NormalConfig};
pub use outliers::{remove_statistical_outliers, OutlierConfig};
pub use voxel::voxel_downsample;
pub use voxel_hash::{NearestNeighbours, Neighbour, VoxelHashGrid};

use crate::geometry::Pose;
use crate::{Error, Result};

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
    /// True when that eigenvalue is below the configured fraction of the largest one.
    pub degenerate: bool,
    /// The metric actually used by the last scale (point-to-plane may have fallen back).
    pub method_used: IcpMethod,
}

/// Parse a rigid 4x4 (or top 3x4) row-major matrix, whitespace or comma separated, as `a_from_b`.
pub fn pose_from_matrix_text(text: &str) -> Result<Pose> {
    let values: Vec<f64> = text
        .split(|c: char| c.is_whitespace() || c == ',')
        .filter(|s| !s.is_empty())
        .map(|s| s.parse::<f64>().map_err(|e| Error::InvalidInput(format!("matrix entry {s:?}: {e}"))))
        .collect::<Result<_>>()?;
    if values.len() != 12 && values.len() != 16 {
        return Err(Error::InvalidInput(format!("expected 12 or 16 matrix entries, got {}", values.len())));
    }
    if values.iter().any(|v| !v.is_finite()) {
        return Err(Error::InvalidInput("matrix entries must be finite".into()));
    }
    let row = |r: usize| DVec3::new(values[4 * r], values[4 * r + 1], values[4 * r + 2]);
    let rotation = DMat3::from_cols(row(0), row(1), row(2)).transpose();
    let orthonormality_error = (rotation.transpose() * rotation - DMat3::IDENTITY).to_cols_array();
    if orthonormality_error.iter().any(|e| e.abs() > 1e-3) || rotation.determinant() < 0.0 {
        return Err(Error::InvalidInput("the 3x3 block is not a rotation (R^T R != I or det < 0)".into()));
    }
    Ok(Pose::from_mat3_translation(rotation, DVec3::new(values[3], values[7], values[11])))
}

/// The pose as a 4x4 row-major matrix text (one row a line).
pub fn matrix_text(pose: &Pose) -> String {
    let r = DMat3::from_quat(pose.rotation);
    let t = pose.translation;
    let mut out = String::new();
    for i in 0..3 {
        let row = r.row(i);
        out += &format!("{:.9} {:.9} {:.9} {:.9}\n", row.x, row.y, row.z, t[i]);
    }
    out += "0 0 0 1\n";
    out
}
