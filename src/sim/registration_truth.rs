//! Registration against the simulator's truth: a scan pair of the simulated KITTI sequence with its
//! true relative pose, and how far an estimated `target_from_source` is from it.

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::geometry::Pose;
use crate::trajectory::kitti::read_kitti;
use crate::{Error, Result};

/// Two scans of a simulated KITTI sequence and their true relative pose.
#[derive(Debug, Clone, PartialEq)]
pub struct ScanPair {
    /// The scan registered onto the other (`velodyne/NNNNNN.bin`).
    pub source_scan: PathBuf,
    /// The scan it is registered onto.
    pub target_scan: PathBuf,
    /// `target_from_source` from the sequence's poses.txt (poses of the scans' start times).
    pub true_target_from_source: Pose,
}

/// Scans `target` and `source` of the KITTI-format sequence `kitti/<lidar>` that `georay sim`
/// wrote under `dataset`.
pub fn kitti_scan_pair(dataset: &Path, lidar: &str, target: usize, source: usize) -> Result<ScanPair> {
    let seq = dataset.join("kitti").join(lidar);
    let poses_path = seq.join("poses.txt");
    let poses = read_kitti(&poses_path, None)?;
    let pose = |i: usize| {
        poses.poses().get(i).copied().ok_or_else(|| {
            Error::InvalidInput(format!("{}: scan {i} asked, the sequence has {}", poses_path.display(), poses.len()))
        })
    };
    let true_target_from_source = pose(target)?.inverse() * pose(source)?;
    let scan = |i: usize| seq.join("velodyne").join(format!("{i:06}.bin"));
    Ok(ScanPair { source_scan: scan(source), target_scan: scan(target), true_target_from_source })
}

/// How far a registration is from the truth.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RegistrationScore {
    /// Translation of `truth^-1 * estimate`, metres.
    pub error_m: f64,
    /// Rotation angle of `truth^-1 * estimate`, degrees.
    pub error_deg: f64,
    /// Length of the true step (translation of the true `target_from_source`), metres.
    pub true_step_m: f64,
}

/// Scores an estimated `target_from_source` against the true one.
pub fn score_registration(true_target_from_source: &Pose, target_from_source: &Pose) -> RegistrationScore {
    let delta = true_target_from_source.inverse() * *target_from_source;
    RegistrationScore {
        error_m: delta.translation.length(),
        error_deg: delta.rotation.to_axis_angle().1.abs().to_degrees(),
        true_step_m: true_target_from_source.translation.length(),
    }
}
