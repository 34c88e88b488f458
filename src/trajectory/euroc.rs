//! EuRoC MAV ground truth CSV: `#timestamp [ns], p_RS_R_x/y/z [m], q_RS_w/x/y/z, ...` (extra
//! velocity and bias columns ignored); pose = `world(R)_from_body(S)`, times converted to seconds.

use std::fmt::Write as _;
use std::path::Path;

use glam::{DQuat, DVec3};

use super::text::{check_increasing, data_lines, empty_error, line_error, parse_numbers, read_text, write_atomic};
use super::tum::checked_quat;
use super::Trajectory;
use crate::geometry::Pose;
use crate::{Error, Result};

/// Seconds from integer nanoseconds without losing the fraction to the large integer part.
pub fn seconds_from_ns(ns: i64) -> f64 {
    (ns.div_euclid(1_000_000_000)) as f64 + (ns.rem_euclid(1_000_000_000)) as f64 * 1e-9
}

/// Read a EuRoC ground-truth (or any `timestamp_ns,px,py,pz,qw,qx,qy,qz[,...]`) CSV.
pub fn read_euroc(path: &Path) -> Result<Trajectory> {
    let text = read_text(path)?;
    let mut times_s = Vec::new();
    let mut poses = Vec::new();
    let mut columns: Option<(usize, usize)> = None;
    for (i, line) in data_lines(&text) {
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() < 8 {
            return Err(line_error(
                path,
                i,
                format!("expected at least 8 columns (timestamp ns, p xyz, q wxyz), found {}", fields.len()),
            ));
        }
        // Extra columns (velocity, biases) are allowed, but every row has as many as the first.
        match columns {
            Some((n, first)) if n != fields.len() => {
                return Err(line_error(
                    path,
                    i,
                    format!("{} columns, line {} has {n} (every row needs the same columns)", fields.len(), first + 1),
                ))
            }
            None => columns = Some((fields.len(), i)),
            _ => {}
        }
        let ns: i64 = fields[0]
            .parse()
            .map_err(|_| line_error(path, i, format!("timestamp '{}' is not an integer of nanoseconds", fields[0])))?;
        let v = parse_numbers(path, i, &fields[1..8].join(","), 7, "p_RS_R xyz, q_RS wxyz")?;
        let t = seconds_from_ns(ns);
        check_increasing(path, i as u64, &format!("line {}", i + 1), times_s.last().copied(), t)?;
        let q = checked_quat(path, i, DQuat::from_xyzw(v[4], v[5], v[6], v[3]))?;
        times_s.push(t);
        poses.push(Pose::new(q, DVec3::new(v[0], v[1], v[2])));
    }
    if times_s.is_empty() {
        return Err(empty_error(path, "CSV row"));
    }
    Trajectory::new(times_s, poses).map_err(|e| Error::format(path, None, e.to_string()))
}

/// Write the pose columns of a EuRoC CSV atomically (times rounded to whole nanoseconds).
pub fn write_euroc(path: &Path, trajectory: &Trajectory) -> Result<()> {
    let mut text = String::from(
        "#timestamp [ns],p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],q_RS_w [],q_RS_x [],q_RS_y [],q_RS_z []\n",
    );
    for (t, p) in trajectory.times_s().iter().zip(trajectory.poses()) {
        let ns = (t.trunc() as i64) * 1_000_000_000 + (t.fract() * 1e9).round() as i64;
        let (tr, q) = (p.translation, p.rotation);
        // fmt::Write into a String cannot fail.
        let _ = writeln!(text, "{ns},{},{},{},{},{},{},{}", tr.x, tr.y, tr.z, q.w, q.x, q.y, q.z);
    }
    write_atomic(path, |out| out.write_all(text.as_bytes()))
}
