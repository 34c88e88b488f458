//! KITTI-style scan sequences: `velodyne/NNNNNN.bin` (+ optional `NNNNNN.time`, one little-endian
//! f32 per point: seconds after the sweep start), `times.txt`, optional `sequence.json`
//! (`time_origin_s`, `body_from_lidar`, `imu_noise`) and `imu.csv`.

use std::path::{Path, PathBuf};

use glam::{DQuat, DVec3};
use serde_json::Value;

use crate::ekf::ImuNoiseDensities;
use crate::geometry::{pose_from_matrix_text, Pose};
use crate::io::{read_kitti_bin, ExtraValues, REFLECTANCE};
use crate::{Error, Result};

/// What `sequence.json` says (every field optional in the file).
#[derive(Debug, Clone, PartialEq)]
pub struct SequenceInfo {
    /// Time of `times.txt`'s zero in the IMU's time base, seconds (0 when absent).
    pub time_origin_s: f64,
    /// IMU body frame from LiDAR frame (None when absent: LiDAR-only odometry only).
    pub body_from_lidar: Option<Pose>,
    /// IMU noise densities (None: the filter's defaults).
    pub imu_noise: Option<ImuNoiseDensities>,
}

/// One scan as read.
#[derive(Debug, Clone, PartialEq)]
pub struct Scan {
    /// Points in the LiDAR frame (at their firing time), metres.
    pub points_m: Vec<DVec3>,
    /// Reflectance 0..1 per point.
    pub reflectance: Vec<f32>,
    /// Per-point seconds after the sweep start, when a `.time` file matches the scan.
    pub times_s: Option<Vec<f32>>,
    /// Why a `.time` file beside the scan was not used (None when there was none or it was used).
    pub times_unusable: Option<String>,
}

/// A KITTI-style sequence folder.
#[derive(Debug, Clone, PartialEq)]
pub struct KittiSequence {
    /// The folder.
    pub dir: PathBuf,
    /// Sweep-start times from `times.txt`, seconds.
    pub times_s: Vec<f64>,
    /// `sequence.json`'s content (defaults when absent).
    pub info: SequenceInfo,
    /// `imu.csv` in the folder, when there is one.
    pub imu_path: Option<PathBuf>,
    /// The `.bin` of each scan of `times.txt` (a missing one is read as an error: the scan is skipped).
    pub scan_files: Vec<PathBuf>,
}

impl KittiSequence {
    /// Open `dir` (needs `times.txt` and `velodyne/`).
    pub fn open(dir: &Path) -> Result<Self> {
        let velodyne = dir.join("velodyne");
        if !velodyne.is_dir() {
            return Err(Error::format(dir, None, "not a KITTI sequence: no velodyne/ folder"));
        }
        let times_path = dir.join("times.txt");
        if !times_path.is_file() {
            return Err(Error::format(dir, None, "not a KITTI sequence: no times.txt (one sweep-start time per scan)"));
        }
        let mut seq = Self::with_times(dir, &times_path)?;
        seq.scan_files = (0..seq.times_s.len()).map(|k| velodyne.join(format!("{k:06}.bin"))).collect();
        Ok(seq)
    }

    /// The sequence of `dir` with its times from `times_path`, `sequence.json` and `imu.csv` from
    /// `dir` when there, and no scan files yet.
    pub(super) fn with_times(dir: &Path, times_path: &Path) -> Result<Self> {
        let times_path = times_path.to_path_buf();
        let times_s = read_scan_times(&times_path)?;
        if times_s.is_empty() {
            return Err(Error::format(&times_path, None, "no scan times"));
        }
        if let Some(k) = times_s.windows(2).position(|w| w[1] <= w[0]) {
            return Err(Error::format(&times_path, Some(k as u64 + 1), "scan times must increase"));
        }
        let json_path = dir.join("sequence.json");
        let info = if json_path.is_file() { read_sequence_json(&json_path)? } else { SequenceInfo::default() };
        let imu = dir.join("imu.csv");
        let imu_path = imu.is_file().then_some(imu);
        Ok(Self { dir: dir.to_path_buf(), times_s, info, imu_path, scan_files: Vec::new() })
    }

    /// Path of scan `k`'s `.bin`.
    pub fn scan_path(&self, k: usize) -> PathBuf {
        match self.scan_files.get(k) {
            Some(p) => p.clone(),
            None => self.dir.join("velodyne").join(format!("{k:06}.bin")),
        }
    }

    /// Read scan `k` with its per-point times when its `.time` file matches it.
    pub fn read_scan(&self, k: usize) -> Result<Scan> {
        let path = self.scan_path(k);
        let (chunk, skipped) = read_kitti_bin(&path)?;
        let reflectance = match chunk.extra_field(REFLECTANCE).map(|f| &f.values) {
            Some(ExtraValues::F32(v)) => v.clone(),
            _ => vec![0.0; chunk.positions_m.len()],
        };
        let time_path = path.with_extension("time");
        let (times_s, times_unusable) = if !time_path.is_file() {
            (None, None)
        } else {
            match read_point_times(&time_path, chunk.positions_m.len() as u64 + skipped) {
                Ok(_) if skipped > 0 => (None, Some(format!("{skipped} non-finite points dropped from the scan"))),
                Ok(t) => (Some(t), None),
                Err(e) => (None, Some(e.to_string())),
            }
        };
        Ok(Scan { points_m: chunk.positions_m, reflectance, times_s, times_unusable })
    }
}

impl Default for SequenceInfo {
    fn default() -> Self {
        Self { time_origin_s: 0.0, body_from_lidar: None, imu_noise: None }
    }
}

/// `times.txt`: one time in seconds a line (blank lines and `#` comments skipped).
fn read_scan_times(path: &Path) -> Result<Vec<f64>> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let t = line.parse::<f64>().ok().filter(|t| t.is_finite()).ok_or_else(|| {
            Error::format(path, Some(i as u64), format!("line {}: {line:?} is not a time in seconds", i + 1))
        })?;
        out.push(t);
    }
    Ok(out)
}

/// A `.time` file: `expected` little-endian f32 seconds, each finite and in [0, 1] s.
fn read_point_times(path: &Path, expected: u64) -> Result<Vec<f32>> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    if bytes.len() as u64 != 4 * expected {
        return Err(Error::format(
            path,
            None,
            format!("{} bytes, expected 4 per point for {expected} points", bytes.len()),
        ));
    }
    let times: Vec<f32> = bytes.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
    if let Some(i) = times.iter().position(|t| !(t.is_finite() && (0.0..=1.0).contains(t))) {
        return Err(Error::format(
            path,
            Some(i as u64),
            format!("point time {} s is not within [0, 1] s of the sweep start", times[i]),
        ));
    }
    Ok(times)
}

/// Parse `sequence.json`.
pub fn read_sequence_json(path: &Path) -> Result<SequenceInfo> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let v: Value = serde_json::from_str(&text).map_err(|e| Error::format(path, None, format!("not JSON: {e}")))?;
    let bad = |key: &str, m: String| Error::Config { path: path.into(), message: format!("{key}: {m}") };
    let time_origin_s = match v.get("time_origin_s") {
        None | Some(Value::Null) => 0.0,
        Some(t) => t.as_f64().filter(|t| t.is_finite()).ok_or_else(|| bad("time_origin_s", "not a number".into()))?,
    };
    let body_from_lidar = match v.get("body_from_lidar") {
        None | Some(Value::Null) => None,
        Some(p) => Some(pose_from_json(p).map_err(|m| bad("body_from_lidar", m))?),
    };
    let noise = v.get("imu_noise").or_else(|| v.get("imu").and_then(|i| i.get("noise").or(Some(i))));
    let imu_noise = match noise {
        Some(n @ Value::Object(_)) => {
            let d = ImuNoiseDensities::default();
            let get = |key: &str, default: f64| -> Result<f64> {
                match n.get(key) {
                    None => Ok(default),
                    Some(x) => x
                        .as_f64()
                        .filter(|x| x.is_finite() && *x >= 0.0)
                        .ok_or_else(|| bad(&format!("imu_noise.{key}"), "not a non-negative number".into())),
                }
            };
            Some(ImuNoiseDensities {
                accel_noise_mps2_per_sqrt_hz: get("accel_noise_mps2_per_sqrt_hz", d.accel_noise_mps2_per_sqrt_hz)?,
                gyro_noise_radps_per_sqrt_hz: get("gyro_noise_radps_per_sqrt_hz", d.gyro_noise_radps_per_sqrt_hz)?,
                accel_bias_walk_mps2_per_sqrt_s: get(
                    "accel_bias_walk_mps2_per_sqrt_s",
                    d.accel_bias_walk_mps2_per_sqrt_s,
                )?,
                gyro_bias_walk_radps_per_sqrt_s: get(
                    "gyro_bias_walk_radps_per_sqrt_s",
                    d.gyro_bias_walk_radps_per_sqrt_s,
                )?,
            })
        }
        _ => None,
    };
    Ok(SequenceInfo { time_origin_s, body_from_lidar, imu_noise })
}

/// A pose from JSON: a 4x4 / 3x4 matrix (nested rows or flat, row-major), or an object with
/// `translation_m` (or `translation`) and `rotation_xyzw` (or `quaternion_xyzw`).
pub fn pose_from_json(v: &Value) -> std::result::Result<Pose, String> {
    let numbers = |v: &Value| -> Option<Vec<f64>> {
        let flat: Vec<&Value> = match v.as_array()?.first()? {
            Value::Array(_) => v.as_array()?.iter().flat_map(|r| r.as_array().into_iter().flatten()).collect(),
            _ => v.as_array()?.iter().collect(),
        };
        flat.iter().map(|x| x.as_f64()).collect()
    };
    let matrix = v.get("matrix").unwrap_or(v);
    if matrix.is_array() {
        let m = numbers(matrix).ok_or("a matrix of numbers expected")?;
        let text = m.iter().map(f64::to_string).collect::<Vec<_>>().join(" ");
        return pose_from_matrix_text(&text).map_err(|e| e.to_string());
    }
    let t = v.get("translation_m").or_else(|| v.get("translation")).and_then(numbers);
    let q = v.get("rotation_xyzw").or_else(|| v.get("quaternion_xyzw")).and_then(numbers);
    match (t.as_deref(), q.as_deref()) {
        (Some(&[x, y, z]), Some(&[qx, qy, qz, qw])) => {
            let q = DQuat::from_xyzw(qx, qy, qz, qw);
            let pose = Pose::new(q, DVec3::new(x, y, z));
            if (q.length() - 1.0).abs() > 1e-3 || !pose.is_finite() {
                return Err(format!("rotation_xyzw must be a unit quaternion, got length {}", q.length()));
            }
            Ok(pose)
        }
        _ => Err("expected a 4x4 matrix or {translation_m: [x, y, z], rotation_xyzw: [x, y, z, w]}".into()),
    }
}
