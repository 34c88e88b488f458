//! Driving paths for simulated sequences: a ground-vehicle path read from a KITTI ground truth
//! (camera frame converted to x forward, y left, z up; elevation dropped) or the straight corridor.

use std::path::Path;

use glam::DVec2;
use serde::Serialize;

use super::platform::Motion;
use crate::trajectory::kitti::read_kitti;
use crate::{Error, Result};

/// A planar path sampled in time: the body origin's ground position and heading.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PathSamples {
    /// Sample times, seconds from the path's own zero, strictly increasing.
    pub times_s: Vec<f64>,
    /// Ground positions in the path world (x, y; z up), metres.
    pub xy_m: Vec<DVec2>,
    /// Heading: ENU yaw of body x (from world +x, counter-clockwise), radians, unwrapped.
    pub yaw_rad: Vec<f64>,
    /// Where the path came from (file and excerpt, or "corridor").
    pub source: String,
    /// Index in the source of the first sample (KITTI pose index; 0 for the corridor).
    pub first_source_index: usize,
    /// Path time of the excerpt's end (samples after it are smoothing margin), seconds.
    pub end_time_s: f64,
}

/// Cumulative arc length of a polyline, metres (first = 0).
pub fn arc_lengths_m(xy_m: &[DVec2]) -> Vec<f64> {
    let mut s = Vec::with_capacity(xy_m.len());
    let mut acc = 0.0;
    for (i, p) in xy_m.iter().enumerate() {
        if i > 0 {
            acc += (*p - xy_m[i - 1]).length();
        }
        s.push(acc);
    }
    s
}

/// Unwrap an angle sequence so consecutive values differ by less than pi.
pub fn unwrap_rad(angles: &mut [f64]) {
    for i in 1..angles.len() {
        let d =
            (angles[i] - angles[i - 1] + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
        angles[i] = angles[i - 1] + d;
    }
}

/// The ground position of a KITTI cam0 pose (x right, y down, z forward, in cam0 at frame 0):
/// world x = cam z (forward at frame 0), y = -cam x (left); cam y (down) is dropped.
pub fn kitti_ground_xy(translation_in_cam0: glam::DVec3) -> DVec2 {
    DVec2::new(translation_in_cam0.z, -translation_in_cam0.x)
}

/// Read `poses_path` (KITTI 3x4 rows) with its `times_path` and keep the stretch from arc length
/// `offset_m` to `offset_m + length_m` (measured on the ground path), plus `margin_samples` on each
/// side where the file has them (for smoothing). Times are re-based so the excerpt's first kept
/// sample is `t = 0` at station `offset_m` (margin samples get negative times).
pub fn kitti_path(
    poses_path: &Path,
    times_path: &Path,
    offset_m: f64,
    length_m: f64,
    margin_samples: usize,
) -> Result<PathSamples> {
    let trajectory = read_kitti(poses_path, Some(times_path))?;
    let poses = trajectory.poses();
    let times = trajectory.times_s();
    let xy: Vec<DVec2> = poses.iter().map(|p| kitti_ground_xy(p.translation)).collect();
    let mut yaw: Vec<f64> = poses
        .iter()
        .map(|p| {
            // Camera forward (z) in cam0: its ground direction gives the heading.
            let f = p.rotation * glam::DVec3::Z;
            (-f.x).atan2(f.z)
        })
        .collect();
    unwrap_rad(&mut yaw);
    let s = arc_lengths_m(&xy);
    let total_m = s.last().copied().unwrap_or(0.0);
    if !(offset_m >= 0.0 && length_m > 0.0 && offset_m + length_m <= total_m + 1e-9) {
        return Err(Error::InvalidInput(format!(
            "{}: path excerpt {offset_m} m + {length_m} m does not fit the {total_m:.1} m path",
            poses_path.display()
        )));
    }
    let i_start = s.partition_point(|&v| v < offset_m);
    let i_end = s.partition_point(|&v| v < offset_m + length_m).min(s.len() - 1);
    let (a, b) = (i_start.saturating_sub(margin_samples), (i_end + margin_samples).min(s.len() - 1));
    if b < a + 4 {
        return Err(Error::InvalidInput(format!("{}: path excerpt has under 4 poses", poses_path.display())));
    }
    let t0 = times[i_start];
    Ok(PathSamples {
        times_s: times[a..=b].iter().map(|t| t - t0).collect(),
        xy_m: xy[a..=b].to_vec(),
        yaw_rad: yaw[a..=b].to_vec(),
        source: format!("{} poses {a}..={b} (excerpt {offset_m} m + {length_m} m)", poses_path.display()),
        first_source_index: a,
        end_time_s: times[i_end] - t0,
    })
}

/// The straight corridor's drive (the corridor scene's MMS car, weave and speed variation
/// included) as a path sampled at 10 Hz over `length_m` metres of road from x = 5 m.
pub fn corridor_path(length_m: f64) -> PathSamples {
    let motion = Motion::mms_car(0.0, -1.75);
    let motion = Motion { start_m: glam::DVec3::new(5.0, -1.75, 1.9), ..motion };
    let duration_s = (length_m / motion.speed_mps).max(1.0);
    let n = (duration_s * 10.0).ceil() as usize + 1;
    let times_s: Vec<f64> = (0..n).map(|k| k as f64 * 0.1).collect();
    let xy_m = times_s.iter().map(|&t| motion.position_m(t).truncate()).collect();
    let mut yaw_rad: Vec<f64> = times_s
        .iter()
        .map(|&t| {
            let v = motion.velocity_mps(t);
            v.y.atan2(v.x)
        })
        .collect();
    unwrap_rad(&mut yaw_rad);
    let end_time_s = times_s[n - 1];
    PathSamples { times_s, xy_m, yaw_rad, source: format!("corridor {length_m} m"), first_source_index: 0, end_time_s }
}
