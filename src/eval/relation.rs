//! Pose relations: which scalar an error pose `E` becomes, exactly as evo defines them.

use glam::DMat3;
use serde::Serialize;

use super::poses::{rotation_distance_sq, PoseMatrix};
use crate::geometry::linalg::horn_rotation;

/// The scalar taken from an error pose `E` (evo's `--pose_relation`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PoseRelation {
    /// |t_E|, metres (evo's `trans_part`, its default).
    #[default]
    Trans,
    /// |R_E - I|_F, unitless (evo's `rot_part`; about the angle in radians times sqrt(2) when small).
    Rot,
    /// |E - I|_F of the 4x4 matrix, unitless (evo's `full`).
    Full,
    /// Rotation angle of R_E, degrees (evo's `angle_deg`).
    AngleDeg,
    /// Rotation angle of R_E, radians (evo's `angle_rad`).
    AngleRad,
}

impl PoseRelation {
    /// Unit of the errors, for tables and plots.
    pub fn unit(self) -> &'static str {
        match self {
            Self::Trans => "m",
            Self::Rot | Self::Full => "unitless",
            Self::AngleDeg => "deg",
            Self::AngleRad => "rad",
        }
    }

    /// The error of the error pose `e`.
    pub fn error(self, e: &PoseMatrix) -> f64 {
        match self {
            Self::Trans => e.translation.length(),
            Self::Rot => rotation_distance_sq(&e.rotation).sqrt(),
            Self::Full => e.distance_from_identity(),
            Self::AngleDeg => rotation_angle_rad(&e.rotation).to_degrees(),
            Self::AngleRad => rotation_angle_rad(&e.rotation),
        }
    }
}

/// Rotation angle of the rotation nearest to `m` (its orthogonal polar factor, which is what
/// scipy's `Rotation.from_matrix` takes for a slightly non-orthonormal matrix, as KITTI files
/// hold): the polar factor maximises tr(R^T m), which is Horn's problem with cross-covariance m^T.
pub fn rotation_angle_rad(m: &DMat3) -> f64 {
    let cross = m.to_cols_array_2d();
    let q = horn_rotation(&cross);
    2.0 * q.xyz().length().atan2(q.w.abs())
}
