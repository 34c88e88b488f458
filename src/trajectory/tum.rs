//! TUM RGB-D trajectory text: `timestamp tx ty tz qx qy qz qw` per line, `#` comments.
//!
//! The pose is `world_from_body` of whatever frame the file describes (for TUM ground truth, the
//! mocap body; for SLAM estimates usually the camera), seconds, metres, Hamilton quaternion.

use std::fmt::Write as _;
use std::path::Path;

use glam::{DQuat, DVec3};

use super::text::{check_increasing, data_lines, empty_error, line_error, parse_array, read_text, write_atomic};
use super::Trajectory;
use crate::geometry::Pose;
use crate::{Error, Result};

/// A quaternion whose norm differs from 1 by more than this is rejected rather than normalised
/// (files print 4-9 decimals, so honest rounding stays far below it).
pub const QUATERNION_NORM_TOLERANCE: f64 = 1e-2;

/// Unit quaternion from stored components, or an error naming the line.
pub(crate) fn checked_quat(path: &Path, line_index: usize, q: DQuat) -> Result<DQuat> {
    let norm = q.length();
    if (norm - 1.0).abs() > QUATERNION_NORM_TOLERANCE {
        return Err(line_error(
            path,
            line_index,
            format!("quaternion norm {norm} is not 1 (expected a unit quaternion)"),
        ));
    }
    Ok(q / norm)
}

/// TUM records as stored, repeated timestamps included (evo keeps them and so does trajectory
/// evaluation, for parity); times must not decrease.
pub fn read_tum_records(path: &Path) -> Result<(Vec<f64>, Vec<Pose>)> {
    let text = read_text(path)?;
    let mut times_s = Vec::new();
    let mut poses = Vec::new();
    for (i, line) in data_lines(&text) {
        let v: [f64; 8] = parse_array(path, i, line, "timestamp tx ty tz qx qy qz qw")?;
        if times_s.last() != Some(&v[0]) {
            check_increasing(path, i as u64, &format!("line {}", i + 1), times_s.last().copied(), v[0])?;
        }
        let q = checked_quat(path, i, DQuat::from_xyzw(v[4], v[5], v[6], v[7]))?;
        times_s.push(v[0]);
        poses.push(Pose::new(q, DVec3::new(v[1], v[2], v[3])));
    }
    if times_s.is_empty() {
        return Err(empty_error(path, "line 'timestamp tx ty tz qx qy qz qw'"));
    }
    Ok((times_s, poses))
}

/// Read a TUM trajectory; times must not decrease. A line repeating the previous timestamp exactly
/// (SLAM estimates do this, e.g. evo's V102.txt) replaces the previous pose, with a warning.
pub fn read_tum(path: &Path) -> Result<Trajectory> {
    let (all_times_s, all_poses) = read_tum_records(path)?;
    let stored = all_times_s.len();
    let mut times_s: Vec<f64> = Vec::with_capacity(all_times_s.len());
    let mut poses: Vec<Pose> = Vec::with_capacity(all_poses.len());
    for (t, pose) in all_times_s.into_iter().zip(all_poses) {
        match poses.last_mut() {
            Some(last) if times_s.last() == Some(&t) => *last = pose,
            _ => {
                times_s.push(t);
                poses.push(pose);
            }
        }
    }
    let duplicates = stored - times_s.len();
    if duplicates > 0 {
        tracing::warn!("{}: {duplicates} repeated timestamps; the later pose of each was kept", path.display());
    }
    Trajectory::new(times_s, poses).map_err(|e| Error::format(path, None, e.to_string()))
}

/// Write a TUM trajectory atomically; numbers use Rust's shortest round-trip form, so reading the
/// file back gives the same f64 values.
pub fn write_tum(path: &Path, trajectory: &Trajectory) -> Result<()> {
    let mut text = String::from("# timestamp tx ty tz qx qy qz qw\n");
    for (t, p) in trajectory.times_s().iter().zip(trajectory.poses()) {
        let (tr, q) = (p.translation, p.rotation);
        // fmt::Write into a String cannot fail.
        let _ = writeln!(text, "{t} {} {} {} {} {} {} {}", tr.x, tr.y, tr.z, q.x, q.y, q.z, q.w);
    }
    write_atomic(path, |out| out.write_all(text.as_bytes()))
}
