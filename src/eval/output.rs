//! Writing the aligned estimate in the estimate's own format (atomically, through the trajectory
//! writers).

use std::path::Path;

use glam::DQuat;

use super::evaluate::Evaluation;
use super::poses::PoseSeries;
use crate::geometry::Pose;
use crate::trajectory::{csv, euroc, kitti, tum, Trajectory, TrajectoryFormat};
use crate::{Error, Result};

/// Write the aligned, associated estimate poses to `path` in `estimate`'s format (KITTI poses only:
/// no times file). Pairs repeating the previous time (TUM) keep the later pose, as the TUM reader
/// does. An SBET estimate cannot be written back (its records are geodetic): an error.
pub fn write_aligned_estimate(path: &Path, estimate: &PoseSeries, evaluation: &Evaluation) -> Result<()> {
    let mut times_s: Vec<f64> = Vec::with_capacity(evaluation.aligned_estimate.len());
    let mut poses: Vec<Pose> = Vec::with_capacity(evaluation.aligned_estimate.len());
    for (k, p) in evaluation.aligned_estimate.iter().enumerate() {
        let t = match &evaluation.associated.est_times_s {
            Some(times) => times[k],
            None => k as f64,
        };
        let pose = Pose::new(DQuat::from_mat3(&p.rotation).normalize(), p.translation);
        match poses.last_mut() {
            Some(last) if times_s.last().is_some_and(|&prev| t <= prev) => *last = pose,
            _ => {
                times_s.push(t);
                poses.push(pose);
            }
        }
    }
    let trajectory = Trajectory::new(times_s, poses).map_err(|e| Error::format(path, None, e.to_string()))?;
    match estimate.format {
        TrajectoryFormat::Tum => tum::write_tum(path, &trajectory),
        TrajectoryFormat::Kitti => kitti::write_kitti(path, &trajectory),
        TrajectoryFormat::Euroc => euroc::write_euroc(path, &trajectory),
        TrajectoryFormat::Csv => csv::write_csv(path, &trajectory),
        TrajectoryFormat::Sbet => Err(Error::Unsupported {
            path: path.to_path_buf(),
            message: "an aligned SBET estimate cannot be written as SBET (geodetic records); evaluate a \
                      TUM/CSV export instead"
                .into(),
        }),
    }
}
