//! Poses as evaluation computes with them: 3x3 matrix + translation as stored, and the loader that
//! reads any trajectory file (with optional times) into a [`PoseSeries`].

use std::path::{Path, PathBuf};

use glam::{DMat3, DVec3};

use crate::trajectory::{self, kitti, tum, ReadOptions, TrajectoryFormat};
use crate::{Error, Result};

/// A pose `world_from_body` as a 3x3 matrix and a translation: KITTI files keep their printed
/// (slightly non-orthonormal) digits, as evo and the KITTI devkit compute with them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseMatrix {
    /// Rotation block.
    pub rotation: DMat3,
    /// Translation, metres.
    pub translation: DVec3,
}

impl PoseMatrix {
    /// The identity pose.
    pub const IDENTITY: Self = Self { rotation: DMat3::IDENTITY, translation: DVec3::ZERO };

    /// From a rotation block and a translation.
    pub fn new(rotation: DMat3, translation: DVec3) -> Self {
        Self { rotation, translation }
    }

    /// The inverse with the transposed rotation block (evo's `se3_inverse`).
    pub fn inverse_rigid(&self) -> Self {
        let r = self.rotation.transpose();
        Self { rotation: r, translation: -(r * self.translation) }
    }

    /// The inverse with the general 3x3 inverse (the KITTI devkit inverts the 4x4 matrix).
    pub fn inverse_general(&self) -> Self {
        let r = self.rotation.inverse();
        Self { rotation: r, translation: -(r * self.translation) }
    }

    /// `self * other` as 4x4 matrices.
    pub fn compose(&self, other: &PoseMatrix) -> Self {
        Self {
            rotation: self.rotation * other.rotation,
            translation: self.rotation * other.translation + self.translation,
        }
    }

    /// Frobenius norm of the 4x4 matrix minus identity: `sqrt(|R - I|_F^2 + |t|^2)`.
    pub fn distance_from_identity(&self) -> f64 {
        (rotation_distance_sq(&self.rotation) + self.translation.length_squared()).sqrt()
    }

    /// True when every entry is finite.
    pub fn is_finite(&self) -> bool {
        self.rotation.is_finite() && self.translation.is_finite()
    }
}

/// `|R - I|_F^2`.
pub(crate) fn rotation_distance_sq(r: &DMat3) -> f64 {
    let d = *r - DMat3::IDENTITY;
    d.x_axis.length_squared() + d.y_axis.length_squared() + d.z_axis.length_squared()
}

/// A trajectory as evaluation reads it: poses with times, or (KITTI without a times file) without.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseSeries {
    /// The file it came from (named in errors).
    pub path: PathBuf,
    /// Its format.
    pub format: TrajectoryFormat,
    /// Times in seconds, non-decreasing (TUM lines may repeat a time, as evo keeps them); None for
    /// an index-only KITTI file.
    pub times_s: Option<Vec<f64>>,
    /// The poses.
    pub poses: Vec<PoseMatrix>,
}

impl PoseSeries {
    /// Number of poses.
    pub fn len(&self) -> usize {
        self.poses.len()
    }

    /// True when there are no poses.
    pub fn is_empty(&self) -> bool {
        self.poses.is_empty()
    }
}

/// Read a trajectory file of any format georay reads. `times_path` gives a KITTI file stamps (one
/// time per line); without it a `times.txt` in the KITTI file's folder is used when present,
/// otherwise the KITTI file is index-only. A times file for a timed format is an error.
pub fn read_pose_series(path: &Path, times_path: Option<&Path>) -> Result<PoseSeries> {
    let format = trajectory::detect_trajectory_format(path)?.ok_or_else(|| {
        Error::format(path, None, "not a trajectory file (expected TUM, KITTI, EuRoC, SBET or georay CSV)")
    })?;
    if times_path.is_some() && format != TrajectoryFormat::Kitti {
        return Err(Error::Config {
            path: path.to_path_buf(),
            message: format!("is a {} file with its own times; a times file is only for KITTI poses", format.name()),
        });
    }
    let series = |times_s, poses| PoseSeries { path: path.to_path_buf(), format, times_s, poses };
    match format {
        TrajectoryFormat::Kitti => {
            let poses: Vec<PoseMatrix> =
                kitti::read_kitti_matrices(path)?.into_iter().map(|(r, t)| PoseMatrix::new(r, t)).collect();
            let beside = path.parent().map(|d| d.join("times.txt")).filter(|p| p.is_file());
            let times_s = match times_path.map(Path::to_path_buf).or(beside) {
                Some(tp) => Some(kitti::read_times(&tp, poses.len())?),
                None => None,
            };
            Ok(series(times_s, poses))
        }
        TrajectoryFormat::Tum => {
            let (times_s, poses) = tum::read_tum_records(path)?;
            Ok(series(Some(times_s), poses.iter().map(from_pose).collect()))
        }
        _ => {
            let t = trajectory::read_trajectory(path, format, &ReadOptions::default())?;
            Ok(series(Some(t.times_s().to_vec()), t.poses().iter().map(from_pose).collect()))
        }
    }
}

fn from_pose(p: &crate::geometry::Pose) -> PoseMatrix {
    PoseMatrix::new(DMat3::from_quat(p.rotation), p.translation)
}
