//! Aligning an estimate to its reference: origin, 4-DoF (yaw about gravity + translation),
//! SE(3) and Sim(3) (Umeyama 1991, with Horn's closed-form rotation).

use glam::{DMat3, DVec3};
use serde::Serialize;

use super::poses::PoseMatrix;
use crate::geometry::linalg::{horn_rotation, symmetric_eigen};
use crate::{Error, Result};

/// The alignment applied to the estimate before the errors are computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AlignMode {
    /// Compare as given (evo's default).
    #[default]
    None,
    /// First estimate pose onto the first reference pose (evo's `--align_origin`).
    Origin,
    /// Rotation about the gravity axis + translation, from positions (scale 1).
    FourDof,
    /// Rotation + translation, Umeyama without scale (evo's `-a`).
    Se3,
    /// Rotation + translation + scale, Umeyama (evo's `-as`).
    Sim3,
}

impl AlignMode {
    /// Fewest pose pairs the alignment can be computed from.
    pub fn min_poses(self) -> usize {
        match self {
            Self::None | Self::Origin => 1,
            Self::FourDof => 2,
            Self::Se3 | Self::Sim3 => 3,
        }
    }
}

/// The vertical axis of the world frame (z for ENU/NED-like frames, y for KITTI's camera frame).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GravityAxis {
    /// x is vertical.
    X,
    /// y is vertical (KITTI ground truth: camera 0 at frame 0, y down).
    Y,
    /// z is vertical.
    #[default]
    Z,
}

impl GravityAxis {
    /// Index of the axis (x 0, y 1, z 2).
    pub fn index(self) -> usize {
        match self {
            Self::X => 0,
            Self::Y => 1,
            Self::Z => 2,
        }
    }

    /// The two horizontal axes `(a, b)` with `a x b` = the gravity axis (right-handed, cyclic).
    pub fn horizontal(self) -> (usize, usize) {
        let g = self.index();
        ((g + 1) % 3, (g + 2) % 3)
    }

    /// Unit vector of the axis.
    pub fn unit(self) -> DVec3 {
        let mut v = DVec3::ZERO;
        v[self.index()] = 1.0;
        v
    }
}

/// `ref_from_est` as a similarity: `p_ref = scale * rotation * p_est + translation` for positions,
/// `R_ref = rotation * R_est` for orientations (evo's order: scale the translations, then
/// left-multiply by `[rotation | translation]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Alignment {
    /// Which alignment this is.
    pub mode: AlignMode,
    /// Rotation, row-major 3x3.
    pub rotation: [[f64; 3]; 3],
    /// Translation, metres.
    pub translation_m: [f64; 3],
    /// Scale (1 except for Sim(3)).
    pub scale: f64,
    /// Pose pairs the alignment was computed from.
    pub poses_used: usize,
}

impl Alignment {
    fn new(mode: AlignMode, rotation: DMat3, translation: DVec3, scale: f64, poses_used: usize) -> Self {
        let r = rotation.transpose().to_cols_array_2d();
        Self { mode, rotation: r, translation_m: translation.to_array(), scale, poses_used }
    }

    /// The rotation as a matrix.
    pub fn rotation_matrix(&self) -> DMat3 {
        DMat3::from_cols_array_2d(&self.rotation).transpose()
    }

    /// Apply to one estimate pose.
    pub fn apply(&self, pose: &PoseMatrix) -> PoseMatrix {
        let r = self.rotation_matrix();
        let t = DVec3::from_array(self.translation_m);
        PoseMatrix::new(r * pose.rotation, r * (self.scale * pose.translation) + t)
    }

    /// Yaw of the rotation about `gravity`, radians (meaningful for 4-DoF).
    pub fn yaw_rad(&self, gravity: GravityAxis) -> f64 {
        let (a, b) = gravity.horizontal();
        let m = self.rotation_matrix();
        m.col(a)[b].atan2(m.col(a)[a])
    }
}

/// Compute the alignment of `estimate` onto `reference` (paired poses) from the first `n_align`
/// pairs (all when None; evo's `--n_to_align`).
pub fn align(
    mode: AlignMode,
    reference: &[PoseMatrix],
    estimate: &[PoseMatrix],
    n_align: Option<usize>,
    gravity: GravityAxis,
) -> Result<Alignment> {
    let n = n_align.unwrap_or(reference.len()).min(reference.len()).min(estimate.len());
    if n < mode.min_poses() {
        return Err(Error::InvalidInput(format!(
            "{mode:?} alignment needs at least {} associated poses, got {n}",
            mode.min_poses()
        )));
    }
    let (q, p) = (&reference[..n], &estimate[..n]);
    match mode {
        AlignMode::None => Ok(Alignment::new(mode, DMat3::IDENTITY, DVec3::ZERO, 1.0, 0)),
        AlignMode::Origin => {
            // evo: ref_0 * inverse(est_0), the inverse with the transposed rotation block.
            let t = q[0].compose(&p[0].inverse_rigid());
            Ok(Alignment::new(mode, t.rotation, t.translation, 1.0, 1))
        }
        AlignMode::FourDof => four_dof(q, p, gravity),
        AlignMode::Se3 | AlignMode::Sim3 => umeyama(mode, q, p),
    }
}

fn centroid(poses: &[PoseMatrix]) -> DVec3 {
    poses.iter().map(|p| p.translation).sum::<DVec3>() / poses.len() as f64
}

/// Umeyama (1991): centroids (eq. 34-35), variance of the estimate (eq. 36), cross-covariance
/// (eq. 38); the rotation maximising tr(R^T Sigma_xy) by Horn's quaternion (the same proper rotation
/// as eq. 39-40's SVD with the reflection fix); scale c = tr(D S) / sigma_x^2 = tr(R^T Sigma_xy) /
/// sigma_x^2 (eq. 42); translation t = mu_y - c R mu_x (eq. 41).
fn umeyama(mode: AlignMode, reference: &[PoseMatrix], estimate: &[PoseMatrix]) -> Result<Alignment> {
    let n = reference.len() as f64;
    let (mu_x, mu_y) = (centroid(estimate), centroid(reference));
    let mut cross = [[0.0; 3]; 3];
    let mut variance_x = 0.0;
    for (p, q) in estimate.iter().zip(reference) {
        let (x, y) = (p.translation - mu_x, q.translation - mu_y);
        variance_x += x.length_squared();
        for (i, row) in cross.iter_mut().enumerate() {
            for (j, c) in row.iter_mut().enumerate() {
                *c += x[i] * y[j];
            }
        }
    }
    variance_x /= n;
    // Rank check (evo refuses fewer than 2 non-zero singular values): eigenvalues of S^T S.
    let s = DMat3::from_cols_array_2d(&cross).transpose();
    let gram = (s.transpose() * s).transpose().to_cols_array_2d();
    let (values, _) = symmetric_eigen(&gram);
    if values[1].is_nan() || values[1] <= 1e-24 * values[2] || !values[2].is_finite() {
        return Err(Error::Degenerate(format!(
            "{mode:?} alignment: the estimate's positions are collinear or identical (cross-covariance rank < 2)"
        )));
    }
    let rotation = DMat3::from_quat(horn_rotation(&cross));
    let scale = if mode == AlignMode::Sim3 {
        // tr(R^T Sigma_xy) = sum_ij R_ij (Sigma_xy)_ij with Sigma_xy = S^T / n.
        let sigma_xy = s.transpose() / n;
        let trace: f64 = (0..3).map(|c| rotation.col(c).dot(sigma_xy.col(c))).sum();
        trace / variance_x
    } else {
        1.0
    };
    let translation = mu_y - scale * (rotation * mu_x);
    Ok(Alignment::new(mode, rotation, translation, scale, reference.len()))
}

/// 4-DoF: the yaw minimising the horizontal squared residuals of centred positions in closed form,
/// theta = atan2(sum (p_a q_b - p_b q_a), sum (p_a q_a + p_b q_b)); then t = mu_ref - R mu_est.
fn four_dof(reference: &[PoseMatrix], estimate: &[PoseMatrix], gravity: GravityAxis) -> Result<Alignment> {
    let (mu_x, mu_y) = (centroid(estimate), centroid(reference));
    let (a, b) = gravity.horizontal();
    let (mut sin_sum, mut cos_sum, mut spread) = (0.0, 0.0, 0.0);
    for (p, q) in estimate.iter().zip(reference) {
        let (x, y) = (p.translation - mu_x, q.translation - mu_y);
        sin_sum += x[a] * y[b] - x[b] * y[a];
        cos_sum += x[a] * y[a] + x[b] * y[b];
        spread += x[a] * x[a] + x[b] * x[b];
    }
    if spread.is_nan() || spread <= 0.0 || sin_sum.hypot(cos_sum) <= 1e-12 * spread {
        return Err(Error::Degenerate(
            "4dof alignment: no horizontal motion to fix the yaw (all positions on one vertical line)".into(),
        ));
    }
    let yaw = sin_sum.atan2(cos_sum);
    let rotation = DMat3::from_axis_angle(gravity.unit(), yaw);
    let translation = mu_y - rotation * mu_x;
    Ok(Alignment::new(AlignMode::FourDof, rotation, translation, 1.0, reference.len()))
}
