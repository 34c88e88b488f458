//! Writers of the simulator's products in the real formats: SBET from a trajectory, KITTI calib,
//! JSON ground truth, LAS chunks from simulated returns.

use std::path::Path;

use glam::{DMat3, DQuat, DVec3};
use serde::Serialize;

use super::lidar::LidarReturn;
use crate::geometry::geodesy::{Geodetic, LocalEnu};
use crate::geometry::{enu_from_ned, roll_pitch_heading_rad_from_quat, Pose};
use crate::io::{write_atomically, ExtraField, ExtraValues, PointChunk};
use crate::trajectory::sbet::SbetRecord;
use crate::trajectory::Trajectory;
use crate::{Error, Result};

/// SBET records of an ENU-world trajectory (world = local ENU about `enu.origin`): positions to
/// geodetic, attitude re-expressed in the local level frame at each position, wander angle 0 so
/// the heading field is the true heading. Velocities are north, east, down (m/s).
pub fn sbet_records(trajectory: &Trajectory, enu: &LocalEnu) -> Vec<SbetRecord> {
    let ned_from_enu = DQuat::from_mat3(&enu_from_ned());
    let times = trajectory.times_s();
    let poses = trajectory.poses();
    (0..poses.len())
        .map(|i| {
            let pose = poses[i];
            let g = enu.geodetic_from_enu(pose.translation);
            let world_from_level = DQuat::from_mat3(&enu.enu_from_local_enu_rotation(g));
            let ned_from_body = ned_from_enu * world_from_level.inverse() * pose.rotation;
            let (roll, pitch, heading) = roll_pitch_heading_rad_from_quat(ned_from_body);
            let (a, b) = (i.saturating_sub(1), (i + 1).min(poses.len() - 1));
            let v_enu =
                if b > a { (poses[b].translation - poses[a].translation) / (times[b] - times[a]) } else { DVec3::ZERO };
            SbetRecord {
                time_s: times[i],
                latitude_rad: g.latitude_rad,
                longitude_rad: g.longitude_rad,
                altitude_m: g.height_m,
                velocity_mps: [v_enu.y, v_enu.x, -v_enu.z],
                roll_rad: roll,
                pitch_rad: pitch,
                heading_rad: heading,
                wander_rad: 0.0,
                accel_mps2: [0.0; 3],
                angular_rate_radps: [0.0; 3],
            }
        })
        .collect()
}

/// The local ENU frame of a simulation.
pub fn local_enu(origin_lat_lon_h: [f64; 3]) -> LocalEnu {
    LocalEnu::new(Geodetic::from_degrees(origin_lat_lon_h[0], origin_lat_lon_h[1], origin_lat_lon_h[2]))
}

/// KITTI odometry calib.txt for a LiDAR-only sequence: P0..P3 a unit pinhole, Tr the identity
/// (poses are given directly for the LiDAR frame).
pub fn write_kitti_odometry_calib(path: &Path) -> Result<()> {
    let p = "1 0 0 0 0 1 0 0 0 0 1 0";
    let text = format!("P0: {p}\nP1: {p}\nP2: {p}\nP3: {p}\nTr: 1 0 0 0 0 1 0 0 0 0 1 0\n");
    write_atomically(path, |f| std::io::Write::write_all(f, text.as_bytes()).map_err(|e| Error::io(path, e)))
}

/// Serialize `value` as pretty JSON to `path`, atomically.
pub fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<()> {
    let text =
        serde_json::to_string_pretty(value).map_err(|e| Error::InvalidInput(format!("{}: {e}", path.display())))?;
    write_atomically(path, |f| std::io::Write::write_all(f, text.as_bytes()).map_err(|e| Error::io(path, e)))
}

/// Chunks for one revolution: what the LAS delivers (points georeferenced with the delivered
/// trajectory and calibration) and the ground truth (true surface points, colours, object ids).
pub fn revolution_chunks(
    returns: &[LidarReturn],
    delivered_world_from_lidar: impl Fn(f64) -> Result<Pose>,
) -> Result<(PointChunk, PointChunk)> {
    let mut positions = Vec::with_capacity(returns.len());
    for r in returns {
        positions.push(delivered_world_from_lidar(r.time_s)?.transform_point(r.point_in_lidar_m));
    }
    let times: Vec<f64> = returns.iter().map(|r| r.time_s).collect();
    let intensity: Vec<u16> = returns.iter().map(|r| r.intensity).collect();
    let delivered = PointChunk {
        positions_m: positions,
        intensity: Some(intensity.clone()),
        gps_time_s: Some(times.clone()),
        ..PointChunk::default()
    };
    let truth = PointChunk {
        positions_m: returns.iter().map(|r| r.true_point_in_world_m).collect(),
        intensity: Some(intensity),
        gps_time_s: Some(times),
        rgb_u16: Some(returns.iter().map(|r| r.true_rgb.map(|c| u16::from(c) * 257)).collect()),
        extra: vec![ExtraField::new("object_id", ExtraValues::U32(returns.iter().map(|r| r.object_id).collect()))],
        ..PointChunk::default()
    };
    Ok((delivered, truth))
}

/// A KITTI .bin chunk (sensor frame, reflectance in [0, 1]) of one revolution.
pub fn kitti_chunk(returns: &[LidarReturn]) -> PointChunk {
    PointChunk {
        positions_m: returns.iter().map(|r| r.point_in_lidar_m).collect(),
        extra: vec![ExtraField::new(
            crate::io::REFLECTANCE,
            ExtraValues::F32(returns.iter().map(|r| f32::from(r.intensity) / 65535.0).collect()),
        )],
        ..PointChunk::default()
    }
}

/// Rotation by a small rotation vector (radians).
pub fn small_rotation(rotation_vector_rad: DVec3) -> DQuat {
    let angle = rotation_vector_rad.length();
    if angle < 1e-15 {
        DQuat::IDENTITY
    } else {
        DQuat::from_axis_angle(rotation_vector_rad / angle, angle)
    }
}

/// Row-major 3x3 of a rotation as nested arrays (JSON-friendly).
pub fn rows_of(m: DMat3) -> [[f64; 3]; 3] {
    let t = m.transpose();
    [t.x_axis.to_array(), t.y_axis.to_array(), t.z_axis.to_array()]
}
