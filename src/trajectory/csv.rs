//! georay's generic trajectory CSV, header-driven: `time_s,x_m,y_m,z_m` plus an orientation, either
//! `qw,qx,qy,qz` (`world_from_body`) or `roll_rad,pitch_rad,heading_rad` (Applanix convention, body
//! x forward, y right, z down, with the world axes x east, y north, z up). Other columns are ignored,
//! columns may come in any order, `#` lines are comments.

use std::fmt::Write as _;
use std::path::Path;

use glam::{DQuat, DVec3};

use super::text::{check_increasing, data_lines, empty_error, line_error, parse_numbers, read_text, write_atomic};
use super::tum::checked_quat;
use super::Trajectory;
use crate::geometry::{enu_from_ned, quat_from_roll_pitch_heading_rad, Pose};
use crate::{Error, Result};

/// The header [`write_csv`] writes.
pub const CSV_HEADER: &str = "time_s,x_m,y_m,z_m,qw,qx,qy,qz";

enum Orientation {
    Quaternion([usize; 4]),
    RollPitchHeading([usize; 3]),
}

/// Read a georay trajectory CSV.
pub fn read_csv(path: &Path) -> Result<Trajectory> {
    let text = read_text(path)?;
    let mut lines = data_lines(&text);
    let (header_index, header) = lines.next().ok_or_else(|| empty_error(path, "header line"))?;
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let column = |name: &str| names.iter().position(|n| *n == name);
    let missing = |what: &str| {
        line_error(
            path,
            header_index,
            format!("header lacks {what} (expected {CSV_HEADER} or time_s,x_m,y_m,z_m,roll_rad,pitch_rad,heading_rad)"),
        )
    };
    let mut position = [0usize; 4];
    for (slot, name) in position.iter_mut().zip(["time_s", "x_m", "y_m", "z_m"]) {
        *slot = column(name).ok_or_else(|| missing(&format!("column '{name}'")))?;
    }
    let orientation = match (column("qw"), column("qx"), column("qy"), column("qz")) {
        (Some(w), Some(x), Some(y), Some(z)) => Orientation::Quaternion([w, x, y, z]),
        _ => match (column("roll_rad"), column("pitch_rad"), column("heading_rad")) {
            (Some(r), Some(p), Some(h)) => Orientation::RollPitchHeading([r, p, h]),
            _ => return Err(missing("an orientation (qw,qx,qy,qz or roll_rad,pitch_rad,heading_rad)")),
        },
    };
    let enu_from_ned = DQuat::from_mat3(&enu_from_ned());
    let mut times_s = Vec::new();
    let mut poses = Vec::new();
    for (i, line) in lines {
        let v = parse_numbers(path, i, line, names.len(), "one value per header column")?;
        let t = v[position[0]];
        check_increasing(path, i as u64, &format!("line {}", i + 1), times_s.last().copied(), t)?;
        let rotation = match orientation {
            Orientation::Quaternion([w, x, y, z]) => checked_quat(path, i, DQuat::from_xyzw(v[x], v[y], v[z], v[w]))?,
            Orientation::RollPitchHeading([r, p, h]) => {
                enu_from_ned * quat_from_roll_pitch_heading_rad(v[r], v[p], v[h])
            }
        };
        times_s.push(t);
        poses.push(Pose::new(rotation, DVec3::new(v[position[1]], v[position[2]], v[position[3]])));
    }
    if times_s.is_empty() {
        return Err(empty_error(path, "data row"));
    }
    Trajectory::new(times_s, poses).map_err(|e| Error::format(path, None, e.to_string()))
}

/// Write a georay trajectory CSV ([`CSV_HEADER`]) atomically, shortest round-trip numbers.
pub fn write_csv(path: &Path, trajectory: &Trajectory) -> Result<()> {
    let mut text = format!("{CSV_HEADER}\n");
    for (t, p) in trajectory.times_s().iter().zip(trajectory.poses()) {
        let (tr, q) = (p.translation, p.rotation);
        // fmt::Write into a String cannot fail.
        let _ = writeln!(text, "{t},{},{},{},{},{},{},{}", tr.x, tr.y, tr.z, q.w, q.x, q.y, q.z);
    }
    write_atomic(path, |out| out.write_all(text.as_bytes()))
}
