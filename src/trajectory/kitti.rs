//! KITTI odometry poses: 12 numbers per line, the row-major 3x4 `[R|t]` of `world_from_camera0`
//! (world = camera 0 at frame 0; camera x right, y down, z forward), with an optional times file.

use std::fmt::Write as _;
use std::path::Path;

use glam::{DMat3, DQuat, DVec3};

use super::text::{
    check_increasing, data_lines, empty_error, line_error, parse_array, parse_numbers, read_text, write_atomic,
};
use super::Trajectory;
use crate::geometry::Pose;
use crate::{Error, Result};

/// Largest accepted `|R^T R - I|` entry: KITTI files print 6-9 significant digits.
pub const ROTATION_ORTHONORMAL_TOLERANCE: f64 = 1e-3;

/// The row-major 3x3 block as a matrix, as stored, checked for orthonormality and
/// right-handedness.
fn checked_matrix(path: &Path, line_index: usize, rows: [[f64; 3]; 3]) -> Result<DMat3> {
    let m = DMat3::from_cols_array_2d(&rows).transpose();
    let gram = m.transpose() * m - DMat3::IDENTITY;
    let worst = gram.to_cols_array().iter().fold(0.0f64, |acc, v| acc.max(v.abs()));
    if worst > ROTATION_ORTHONORMAL_TOLERANCE || m.determinant() < 0.0 {
        return Err(line_error(
            path,
            line_index,
            format!("3x3 block is not a rotation (|R^T R - I| = {worst:.3e}, det = {:.6})", m.determinant()),
        ));
    }
    Ok(m)
}

/// KITTI poses as stored: `(rotation matrix, translation)` per line, the matrix not
/// re-orthonormalised (evo and the KITTI devkit compute with the printed digits; trajectory
/// evaluation does too, for parity). Lines are checked as by [`read_kitti`].
pub fn read_kitti_matrices(path: &Path) -> Result<Vec<(DMat3, DVec3)>> {
    let text = read_text(path)?;
    let mut poses = Vec::new();
    for (i, line) in data_lines(&text) {
        let v: [f64; 12] = parse_array(path, i, line, "row-major 3x4 [R|t]")?;
        let m = checked_matrix(path, i, [[v[0], v[1], v[2]], [v[4], v[5], v[6]], [v[8], v[9], v[10]]])?;
        poses.push((m, DVec3::new(v[3], v[7], v[11])));
    }
    if poses.is_empty() {
        return Err(empty_error(path, "line of 12 numbers"));
    }
    Ok(poses)
}

/// Read KITTI poses. With `times_path` (one time in seconds per line, as KITTI's `times.txt`) the
/// counts must match; without it pose `i` gets time `i` seconds (the frame index).
pub fn read_kitti(path: &Path, times_path: Option<&Path>) -> Result<Trajectory> {
    let poses: Vec<Pose> =
        read_kitti_matrices(path)?.into_iter().map(|(m, t)| Pose::new(DQuat::from_mat3(&m).normalize(), t)).collect();
    let times_s = match times_path {
        Some(tp) => read_times(tp, poses.len())?,
        None => (0..poses.len()).map(|i| i as f64).collect(),
    };
    Trajectory::new(times_s, poses).map_err(|e| Error::format(path, None, e.to_string()))
}

/// Read a times file (one number per line) that must hold `expected` strictly increasing times.
pub fn read_times(path: &Path, expected: usize) -> Result<Vec<f64>> {
    let text = read_text(path)?;
    let mut times_s: Vec<f64> = Vec::with_capacity(expected);
    for (i, line) in data_lines(&text) {
        let t = parse_numbers(path, i, line, 1, "time in seconds")?[0];
        check_increasing(path, i as u64, &format!("line {}", i + 1), times_s.last().copied(), t)?;
        times_s.push(t);
    }
    if times_s.len() != expected {
        return Err(Error::format(
            path,
            None,
            format!("{} times but the pose file has {expected} poses (expected one time per pose)", times_s.len()),
        ));
    }
    Ok(times_s)
}

fn kitti_line(text: &mut String, p: &Pose) {
    let m = DMat3::from_quat(p.rotation);
    let t = p.translation;
    let r = |row: usize| (m.x_axis[row], m.y_axis[row], m.z_axis[row]);
    let ((a, b, c), (d, e, f), (g, h, i)) = (r(0), r(1), r(2));
    // fmt::Write into a String cannot fail.
    let _ = writeln!(text, "{a} {b} {c} {} {d} {e} {f} {} {g} {h} {i} {}", t.x, t.y, t.z);
}

/// Write KITTI poses atomically (times are not part of the format: see [`write_times`]).
pub fn write_kitti(path: &Path, trajectory: &Trajectory) -> Result<()> {
    let mut text = String::new();
    for p in trajectory.poses() {
        kitti_line(&mut text, p);
    }
    write_atomic(path, |out| out.write_all(text.as_bytes()))
}

/// Write a times file (one time in seconds per line) atomically.
pub fn write_times(path: &Path, times_s: &[f64]) -> Result<()> {
    let mut text = String::new();
    for t in times_s {
        // fmt::Write into a String cannot fail.
        let _ = writeln!(text, "{t}");
    }
    write_atomic(path, |out| out.write_all(text.as_bytes()))
}
