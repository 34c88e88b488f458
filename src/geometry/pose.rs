//! A rigid transform (rotation + translation) in f64, named `a_from_b` by its users.

use glam::{DAffine3, DMat3, DQuat, DVec3};
use serde::{Deserialize, Serialize};

use crate::{Error, Result};

/// Rigid transform `a_from_b`: `point_in_a = rotation * point_in_b + translation`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Rotation `a_from_b` (unit quaternion).
    pub rotation: DQuat,
    /// Origin of frame b expressed in frame a, metres.
    pub translation: DVec3,
}

impl Default for Pose {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Pose {
    /// The identity transform.
    pub const IDENTITY: Self = Self { rotation: DQuat::IDENTITY, translation: DVec3::ZERO };

    /// From a rotation and translation.
    pub fn new(rotation: DQuat, translation: DVec3) -> Self {
        Self { rotation: rotation.normalize(), translation }
    }

    /// From a rotation matrix (orthonormalised through the quaternion) and translation.
    pub fn from_mat3_translation(rotation: DMat3, translation: DVec3) -> Self {
        Self::new(DQuat::from_mat3(&rotation), translation)
    }

    /// Apply to a point.
    pub fn transform_point(&self, point: DVec3) -> DVec3 {
        self.rotation * point + self.translation
    }

    /// Apply to a direction (rotation only).
    pub fn transform_vector(&self, vector: DVec3) -> DVec3 {
        self.rotation * vector
    }

    /// `b_from_a` from `a_from_b`.
    pub fn inverse(&self) -> Self {
        let rotation = self.rotation.inverse();
        Self { rotation, translation: -(rotation * self.translation) }
    }

    /// Composition: `(a_from_b).then(b_from_c)` is `a_from_c`; read as `a_from_b * b_from_c`.
    pub fn compose(&self, b_from_c: &Pose) -> Pose {
        Pose::new(self.rotation * b_from_c.rotation, self.transform_point(b_from_c.translation))
    }

    /// As a glam affine transform.
    pub fn to_affine(&self) -> DAffine3 {
        DAffine3::from_rotation_translation(self.rotation, self.translation)
    }

    /// Interpolate between two poses: translation linearly, rotation by slerp (shortest arc).
    pub fn interpolate(&self, other: &Pose, fraction: f64) -> Pose {
        let translation = self.translation.lerp(other.translation, fraction);
        Pose::new(self.rotation.slerp(other.rotation, fraction), translation)
    }

    /// True when every component is finite.
    pub fn is_finite(&self) -> bool {
        self.rotation.is_finite() && self.translation.is_finite()
    }
}

impl std::ops::Mul for Pose {
    type Output = Pose;
    fn mul(self, rhs: Pose) -> Pose {
        self.compose(&rhs)
    }
}

impl std::ops::Mul<DVec3> for Pose {
    type Output = DVec3;
    fn mul(self, rhs: DVec3) -> DVec3 {
        self.transform_point(rhs)
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compose_and_inverse_agree_with_affine() {
        let a_from_b = Pose::new(DQuat::from_euler(glam::EulerRot::ZYX, 0.3, -0.2, 0.1), DVec3::new(1.0, 2.0, 3.0));
        let b_from_c = Pose::new(DQuat::from_rotation_y(1.0), DVec3::new(-4.0, 0.5, 2.0));
        let p = DVec3::new(0.7, -1.1, 9.0);
        let direct = (a_from_b * b_from_c) * p;
        let affine = a_from_b.to_affine() * b_from_c.to_affine();
        assert!((direct - affine.transform_point3(p)).length() < 1e-12);
        let back = a_from_b.inverse() * (a_from_b * p);
        assert!((back - p).length() < 1e-12);
    }

    #[test]
    fn interpolation_midpoint() {
        let a = Pose::new(DQuat::IDENTITY, DVec3::ZERO);
        let b = Pose::new(DQuat::from_rotation_z(1.0), DVec3::new(2.0, 0.0, 0.0));
        let mid = a.interpolate(&b, 0.5);
        assert!((mid.translation - DVec3::new(1.0, 0.0, 0.0)).length() < 1e-12);
        assert!((mid.rotation * DVec3::X - DQuat::from_rotation_z(0.5) * DVec3::X).length() < 1e-12);
    }
}
