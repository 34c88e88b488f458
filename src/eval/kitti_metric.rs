//! The KITTI odometry metric (devkit `evaluate_odometry.cpp`): drift over 100..800 m segments
//! starting every 10 frames.

use serde::Serialize;

use super::poses::PoseMatrix;
use crate::{Error, Result};

/// Segment lengths of the devkit, metres.
pub const KITTI_SEGMENT_LENGTHS_M: [f64; 8] = [100.0, 200.0, 300.0, 400.0, 500.0, 600.0, 700.0, 800.0];
/// A segment starts every this many frames.
pub const KITTI_STEP_FRAMES: usize = 10;

/// Drift of one segment length (or of all segments), in the units the KITTI benchmark prints.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct KittiDrift {
    /// Segment length, metres (0 for the average over all lengths).
    pub length_m: f64,
    /// Segments averaged.
    pub segments: usize,
    /// Mean translation error / length, percent.
    pub t_err_percent: f64,
    /// Mean rotation error / length, degrees per 100 m.
    pub r_err_deg_per_100m: f64,
    /// The same in the devkit's own unit, degrees per metre (the devkit writes radians per metre).
    pub r_err_deg_per_m: f64,
}

/// The metric: per segment length and averaged over every segment (the devkit's figure).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KittiMetric {
    /// Lengths that had at least one segment.
    pub per_length: Vec<KittiDrift>,
    /// Over all segments of all lengths.
    pub average: KittiDrift,
}

/// One segment's errors: `(first frame, length m, t_err m/m, r_err rad/m)`.
type Segment = (usize, f64, f64, f64);

/// Segments as the devkit computes them on paired poses: path distances from the ground truth;
/// the last frame of a segment is the first whose distance exceeds the start's by more than the
/// length; `E = (P_first^-1 P_last)^-1 (G_first^-1 G_last)` with general matrix inverses;
/// r_err = acos(clamp((tr(R_E) - 1) / 2)) / length and t_err = |t_E| / length.
pub fn kitti_segments(reference: &[PoseMatrix], estimate: &[PoseMatrix]) -> Vec<Segment> {
    let mut distances_m = Vec::with_capacity(reference.len());
    let mut total = 0.0;
    for (i, p) in reference.iter().enumerate() {
        if i > 0 {
            total += (p.translation - reference[i - 1].translation).length();
        }
        distances_m.push(total);
    }
    let mut segments = Vec::new();
    for first in (0..reference.len()).step_by(KITTI_STEP_FRAMES) {
        for &length_m in &KITTI_SEGMENT_LENGTHS_M {
            let target = distances_m[first] + length_m;
            // Distances never decrease, so the first index past `target` is a binary search.
            let last = distances_m.partition_point(|&d| d <= target);
            if last >= reference.len() {
                continue;
            }
            let delta_gt = reference[first].inverse_general().compose(&reference[last]);
            let delta_est = estimate[first].inverse_general().compose(&estimate[last]);
            let e = delta_est.inverse_general().compose(&delta_gt);
            let r = e.rotation;
            let d = 0.5 * (r.x_axis.x + r.y_axis.y + r.z_axis.z - 1.0);
            let r_err = d.clamp(-1.0, 1.0).acos();
            let t_err = e.translation.length();
            segments.push((first, length_m, t_err / length_m, r_err / length_m));
        }
    }
    segments
}

fn drift(length_m: f64, segments: &[&Segment]) -> KittiDrift {
    let n = segments.len() as f64;
    let t = segments.iter().map(|s| s.2).sum::<f64>() / n;
    let r = segments.iter().map(|s| s.3).sum::<f64>() / n;
    KittiDrift {
        length_m,
        segments: segments.len(),
        t_err_percent: 100.0 * t,
        r_err_deg_per_100m: 100.0 * r.to_degrees(),
        r_err_deg_per_m: r.to_degrees(),
    }
}

/// The KITTI metric of paired poses; an error when the trajectory is shorter than 100 m.
pub fn kitti_metric(reference: &[PoseMatrix], estimate: &[PoseMatrix]) -> Result<KittiMetric> {
    let segments = kitti_segments(reference, estimate);
    if segments.is_empty() {
        return Err(Error::InvalidInput(format!(
            "KITTI metric: the reference path is shorter than the shortest segment ({} m)",
            KITTI_SEGMENT_LENGTHS_M[0]
        )));
    }
    let per_length = KITTI_SEGMENT_LENGTHS_M
        .iter()
        .filter_map(|&len| {
            let of_len: Vec<&Segment> = segments.iter().filter(|s| s.1 == len).collect();
            (!of_len.is_empty()).then(|| drift(len, &of_len))
        })
        .collect();
    let all: Vec<&Segment> = segments.iter().collect();
    Ok(KittiMetric { per_length, average: drift(0.0, &all) })
}
