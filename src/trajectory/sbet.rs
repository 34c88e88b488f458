//! Applanix SBET (smoothed best estimate of trajectory): binary records, reader, writer and the
//! conversion to a mapping-frame [`Trajectory`] (the one place SBET angle conventions are handled).
//!
//! A record is 17 little-endian f64 (136 bytes), no header: time (GPS seconds of week), latitude,
//! longitude (rad), ellipsoidal height (m), velocity x/y/z (m/s, in the wander-azimuth navigation
//! frame; z is up: PDAL's 2-point sample's z velocity matches its altitude rate), roll, pitch, heading, wander angle (rad), body acceleration x/y/z (m/s^2), body angular
//! rate x/y/z (rad/s).
//!
//! Orientation conventions, converted here once:
//! - Body frame: x forward, y right, z down; `ned_from_body = Rz(heading) Ry(pitch) Rx(roll)`
//!   ([`quat_from_roll_pitch_heading_rad`]).
//! - Heading: SBET consumers commonly take the heading field as the true heading (clockwise from
//!   true north), the wander angle then only describing the frame of the velocity fields; POS
//!   documentation for some outputs instead gives `true heading = platform heading - wander angle`.
//!   Which holds depends on the export, so [`SbetHeading`] picks it (default [`SbetHeading::True`]);
//!   a wrong choice shows as a yaw error equal to the wander angle.
//! - Level frame NED -> ENU by [`enu_from_ned`], then ENU at the record's position -> mapping frame
//!   ([`MappingFrameConverter::world_from_enu_rotation`]): for UTM that is a rotation by the
//!   meridian convergence (grid north is not true north), for a local ENU frame the small tilt
//!   between the two verticals, for ECEF the full ENU axes.

use std::io::Read;
use std::path::{Path, PathBuf};

use glam::{DQuat, DVec3};

use super::gps_time::{adjusted_standard_gps_time_s, SECONDS_PER_WEEK};
use super::text::write_atomic;
use super::Trajectory;
use crate::geometry::geodesy::{Geodetic, MappingFrame, MappingFrameConverter};
use crate::geometry::{enu_from_ned, quat_from_roll_pitch_heading_rad, Pose};
use crate::{Error, Result};

/// Bytes per SBET record.
pub const SBET_RECORD_BYTES: usize = 136;
/// f64 fields per SBET record.
pub const SBET_FIELDS: usize = 17;

/// Field names in file order, for messages and summaries.
pub const SBET_FIELD_NAMES: [&str; SBET_FIELDS] = [
    "time_s",
    "latitude_rad",
    "longitude_rad",
    "altitude_m",
    "velocity_x_mps",
    "velocity_y_mps",
    "velocity_z_mps",
    "roll_rad",
    "pitch_rad",
    "heading_rad",
    "wander_rad",
    "accel_x_mps2",
    "accel_y_mps2",
    "accel_z_mps2",
    "angular_rate_x_radps",
    "angular_rate_y_radps",
    "angular_rate_z_radps",
];

/// One SBET record, fields as stored.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SbetRecord {
    /// GPS seconds of week.
    pub time_s: f64,
    /// Geodetic latitude, radians.
    pub latitude_rad: f64,
    /// Longitude, radians.
    pub longitude_rad: f64,
    /// Ellipsoidal height, metres.
    pub altitude_m: f64,
    /// Velocity in the wander-azimuth frame, m/s.
    pub velocity_mps: [f64; 3],
    /// Roll, radians (positive right wing down).
    pub roll_rad: f64,
    /// Pitch, radians (positive nose up).
    pub pitch_rad: f64,
    /// Heading, radians (see [`SbetHeading`]).
    pub heading_rad: f64,
    /// Wander angle, radians.
    pub wander_rad: f64,
    /// Body-frame acceleration, m/s^2.
    pub accel_mps2: [f64; 3],
    /// Body-frame angular rate, rad/s.
    pub angular_rate_radps: [f64; 3],
}

impl SbetRecord {
    /// The 17 fields in file order.
    pub fn to_fields(&self) -> [f64; SBET_FIELDS] {
        let [vx, vy, vz] = self.velocity_mps;
        let [ax, ay, az] = self.accel_mps2;
        let [wx, wy, wz] = self.angular_rate_radps;
        [
            self.time_s,
            self.latitude_rad,
            self.longitude_rad,
            self.altitude_m,
            vx,
            vy,
            vz,
            self.roll_rad,
            self.pitch_rad,
            self.heading_rad,
            self.wander_rad,
            ax,
            ay,
            az,
            wx,
            wy,
            wz,
        ]
    }

    /// From the 17 fields in file order.
    pub fn from_fields(f: [f64; SBET_FIELDS]) -> Self {
        Self {
            time_s: f[0],
            latitude_rad: f[1],
            longitude_rad: f[2],
            altitude_m: f[3],
            velocity_mps: [f[4], f[5], f[6]],
            roll_rad: f[7],
            pitch_rad: f[8],
            heading_rad: f[9],
            wander_rad: f[10],
            accel_mps2: [f[11], f[12], f[13]],
            angular_rate_radps: [f[14], f[15], f[16]],
        }
    }

    /// Decode 136 little-endian bytes.
    pub fn from_le_bytes(bytes: &[u8; SBET_RECORD_BYTES]) -> Self {
        let mut fields = [0.0; SBET_FIELDS];
        for (field, chunk) in fields.iter_mut().zip(bytes.chunks_exact(8)) {
            let mut b = [0u8; 8];
            b.copy_from_slice(chunk);
            *field = f64::from_le_bytes(b);
        }
        Self::from_fields(fields)
    }

    /// Encode as 136 little-endian bytes.
    pub fn to_le_bytes(&self) -> [u8; SBET_RECORD_BYTES] {
        let mut bytes = [0u8; SBET_RECORD_BYTES];
        for (chunk, field) in bytes.chunks_exact_mut(8).zip(self.to_fields()) {
            chunk.copy_from_slice(&field.to_le_bytes());
        }
        bytes
    }

    /// The position as a [`Geodetic`].
    pub fn geodetic(&self) -> Geodetic {
        Geodetic::new(self.latitude_rad, self.longitude_rad, self.altitude_m)
    }

    fn check(&self, path: &Path, record: u64) -> Result<()> {
        if let Some(i) = self.to_fields().iter().position(|v| !v.is_finite()) {
            return Err(Error::format(path, Some(record), format!("field {} is not finite", SBET_FIELD_NAMES[i])));
        }
        if self.latitude_rad.abs() > std::f64::consts::FRAC_PI_2 + 1e-9 {
            return Err(Error::format(
                path,
                Some(record),
                format!("latitude {} rad is outside [-pi/2, pi/2] (expected radians)", self.latitude_rad),
            ));
        }
        // Longitudes come as [-pi, pi] or [0, 2 pi]; beyond 2 pi they are not radians.
        if self.longitude_rad.abs() > std::f64::consts::TAU + 1e-9 {
            return Err(Error::format(
                path,
                Some(record),
                format!("longitude {} rad is outside [-2 pi, 2 pi] (expected radians)", self.longitude_rad),
            ));
        }
        Ok(())
    }
}

/// Streaming SBET reader: checks the file size up front, then yields checked records.
pub struct SbetReader {
    path: PathBuf,
    reader: std::io::BufReader<std::fs::File>,
    record_count: u64,
    next_record: u64,
}

impl SbetReader {
    /// Open `path`; a size that is not a whole number of records is an error naming the trailing bytes.
    pub fn open(path: &Path) -> Result<Self> {
        let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
        let size = file.metadata().map_err(|e| Error::io(path, e))?.len();
        let record_bytes = SBET_RECORD_BYTES as u64;
        if size % record_bytes != 0 {
            return Err(Error::format(
                path,
                Some(size / record_bytes),
                format!(
                    "size {size} bytes is not a multiple of the {record_bytes}-byte SBET record: {} trailing bytes \
                     (truncated file?)",
                    size % record_bytes
                ),
            ));
        }
        Ok(Self {
            path: path.to_path_buf(),
            reader: std::io::BufReader::with_capacity(1 << 16, file),
            record_count: size / record_bytes,
            next_record: 0,
        })
    }

    /// Number of records in the file.
    pub fn record_count(&self) -> u64 {
        self.record_count
    }
}

impl Iterator for SbetReader {
    type Item = Result<SbetRecord>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.next_record >= self.record_count {
            return None;
        }
        let record = self.next_record;
        self.next_record += 1;
        let mut bytes = [0u8; SBET_RECORD_BYTES];
        if let Err(e) = self.reader.read_exact(&mut bytes) {
            self.next_record = self.record_count;
            return Some(Err(Error::format(&self.path, Some(record), format!("cannot read record: {e}"))));
        }
        let r = SbetRecord::from_le_bytes(&bytes);
        Some(r.check(&self.path, record).map(|()| r))
    }
}

/// Read every record of an SBET file (checked: whole records, finite fields).
pub fn read_sbet(path: &Path) -> Result<Vec<SbetRecord>> {
    SbetReader::open(path)?.collect()
}

/// Write records as an SBET file, atomically.
pub fn write_sbet(path: &Path, records: &[SbetRecord]) -> Result<()> {
    write_atomic(path, |out| records.iter().try_for_each(|r| out.write_all(&r.to_le_bytes())))
}

/// How the SBET heading field relates to true north.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SbetHeading {
    /// The heading field is the true heading; the wander angle is ignored.
    #[default]
    True,
    /// The heading field is the platform heading in the wander frame: `true = heading - wander`.
    PlatformMinusWander,
}

/// Time base of the converted trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SbetTimeBase {
    /// GPS seconds of week as stored; a week rollover inside the file adds 604800 s from there on.
    #[default]
    SecondsOfWeek,
    /// LAS adjusted standard GPS time for the given GPS week of the first record.
    AdjustedStandard { gps_week: u32 },
}

/// Options of [`sbet_to_trajectory`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SbetOptions {
    /// Mapping frame of the trajectory; None: local ENU about the first record's position.
    pub frame: Option<MappingFrame>,
    /// Interpretation of the heading field.
    pub heading: SbetHeading,
    /// Time base of the trajectory's times.
    pub time_base: SbetTimeBase,
}

/// `world_from_body` of one record in a prepared mapping frame.
pub fn sbet_world_from_body(record: &SbetRecord, frame: &MappingFrameConverter, heading: SbetHeading) -> Result<Pose> {
    let true_heading_rad = match heading {
        SbetHeading::True => record.heading_rad,
        SbetHeading::PlatformMinusWander => record.heading_rad - record.wander_rad,
    };
    let ned_from_body = quat_from_roll_pitch_heading_rad(record.roll_rad, record.pitch_rad, true_heading_rad);
    let enu_from_body = DQuat::from_mat3(&enu_from_ned()) * ned_from_body;
    let g = record.geodetic();
    let world_from_enu = frame.world_from_enu_rotation(g)?;
    Ok(Pose::new(world_from_enu * enu_from_body, frame.world_from_geodetic(g)?))
}

/// Convert SBET records to a [`Trajectory`] of `world_from_body` (body = Applanix IMU body frame).
/// Times must increase strictly (after week-rollover unwrapping); `path` names the source in errors.
pub fn sbet_to_trajectory(path: &Path, records: &[SbetRecord], options: &SbetOptions) -> Result<Trajectory> {
    let first = records.first().ok_or_else(|| Error::format(path, None, "no poses: no SBET records (empty file)"))?;
    let frame = options.frame.unwrap_or(MappingFrame::LocalEnu { origin: first.geodetic() });
    let converter = MappingFrameConverter::new(frame)?;
    let mut times_s = Vec::with_capacity(records.len());
    let mut poses = Vec::with_capacity(records.len());
    let mut week_offset_s = 0.0;
    for (i, r) in records.iter().enumerate() {
        let record = i as u64;
        r.check(path, record)?;
        let mut t = r.time_s + week_offset_s;
        if let Some(&previous) = times_s.last() {
            // A drop of about one week is a rollover at Sunday 00:00, not disorder.
            if t <= previous && previous - t > 0.5 * SECONDS_PER_WEEK {
                week_offset_s += SECONDS_PER_WEEK;
                t += SECONDS_PER_WEEK;
            }
            super::text::check_increasing(path, record, "SBET", Some(previous), t)?;
        }
        times_s.push(t);
        poses.push(sbet_world_from_body(r, &converter, options.heading).map_err(|e| match e {
            Error::InvalidInput(m) => Error::format(path, Some(record), m),
            other => other,
        })?);
    }
    if let SbetTimeBase::AdjustedStandard { gps_week } = options.time_base {
        for t in &mut times_s {
            *t = adjusted_standard_gps_time_s(gps_week, *t);
        }
    }
    Trajectory::new(times_s, poses).map_err(|e| Error::format(path, None, e.to_string()))
}

/// Read an SBET file and convert it ([`read_sbet`] then [`sbet_to_trajectory`]).
pub fn read_sbet_trajectory(path: &Path, options: &SbetOptions) -> Result<Trajectory> {
    sbet_to_trajectory(path, &read_sbet(path)?, options)
}

/// Position of a record in a prepared frame, for callers that need positions only.
pub fn sbet_position(record: &SbetRecord, frame: &MappingFrameConverter) -> Result<DVec3> {
    frame.world_from_geodetic(record.geodetic())
}
