//! KITTI calibration files: object (P0..P3, R0_rect, Tr_velo_to_cam, Tr_imu_to_velo) and odometry
//! (P0..P3, Tr) layouts, as f64 matrices plus the transforms a projection needs.
//!
//! KITTI projects a Velodyne point into rectified image i with `x ~ P_i * R0_rect * Tr_velo_to_cam * X`
//! (R0_rect and Tr padded to 4x4). Every `P_i = K [I | t_i]` shares the rectified intrinsics K; the
//! fourth column holds `K t_i`, the offset of camera i from rectified camera 0 (camera 2: ~6 cm).

use std::collections::BTreeMap;
use std::path::Path;

use glam::{DAffine3, DMat3, DVec3};

use crate::trajectory::text::{line_error, read_text};
use crate::{Error, Result};

/// A 3x4 matrix, row-major: `rows[r][c]`.
pub type Matrix3x4 = [[f64; 4]; 3];

/// Which KITTI benchmark layout a calib file uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KittiCalibKind {
    /// 3D object: P0..P3, R0_rect, Tr_velo_to_cam, Tr_imu_to_velo.
    Object,
    /// Odometry: P0..P3, Tr (Velodyne to rectified camera 0).
    Odometry,
}

/// Pinhole intrinsics of a rectified KITTI camera, pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PinholeIntrinsics {
    /// Focal length along x, pixels.
    pub fx_px: f64,
    /// Focal length along y, pixels.
    pub fy_px: f64,
    /// Principal point x, pixels.
    pub cx_px: f64,
    /// Principal point y, pixels.
    pub cy_px: f64,
}

/// A parsed KITTI calib file.
#[derive(Debug, Clone, PartialEq)]
pub struct KittiCalib {
    /// The layout found.
    pub kind: KittiCalibKind,
    /// P0..P3: rectified projection matrices of cameras 0..3.
    pub projections: [Matrix3x4; 4],
    /// R0_rect: `rectified_from_camera0` (identity for odometry files, already rectified).
    pub rectified_from_camera0: DMat3,
    /// Tr_velo_to_cam (object) or Tr (odometry): `camera0_from_velodyne`, as stored (not
    /// re-orthonormalised).
    pub camera0_from_velodyne: DAffine3,
    /// Tr_imu_to_velo: `velodyne_from_imu` (object files only).
    pub velodyne_from_imu: Option<DAffine3>,
}

/// Largest |R^T R - I| entry accepted for the rotation blocks.
const ROTATION_TOLERANCE: f64 = 1e-3;

fn affine_from_3x4(v: &[f64]) -> DAffine3 {
    let m = DMat3::from_cols_array_2d(&[[v[0], v[1], v[2]], [v[4], v[5], v[6]], [v[8], v[9], v[10]]]).transpose();
    DAffine3::from_mat3_translation(m, DVec3::new(v[3], v[7], v[11]))
}

fn rows_3x4(v: &[f64]) -> Matrix3x4 {
    [[v[0], v[1], v[2], v[3]], [v[4], v[5], v[6], v[7]], [v[8], v[9], v[10], v[11]]]
}

/// `KEY: n n n ...` lines of a calib file; keys whose values are not all numbers are skipped only
/// when they are not keys georay uses (e.g. `calib_time:` in raw-data files).
fn parse_entries(path: &Path) -> Result<BTreeMap<String, (usize, Vec<f64>)>> {
    let text = read_text(path)?;
    let mut entries = BTreeMap::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        let Some((key, values)) = line.split_once(':') else {
            return Err(line_error(path, i, "expected 'KEY: numbers'"));
        };
        let key = key.trim().to_string();
        let parsed: std::result::Result<Vec<f64>, _> = values.split_whitespace().map(str::parse::<f64>).collect();
        match parsed {
            Ok(v) if v.iter().all(|x| x.is_finite()) => {
                entries.insert(key, (i, v));
            }
            _ if KNOWN_KEYS.contains(&key.as_str()) => {
                return Err(line_error(path, i, format!("{key}: values are not all finite numbers")));
            }
            _ => {}
        }
    }
    Ok(entries)
}

const KNOWN_KEYS: [&str; 8] = ["P0", "P1", "P2", "P3", "R0_rect", "Tr_velo_to_cam", "Tr_imu_to_velo", "Tr"];

impl KittiCalib {
    /// Read an object or odometry calib file (detected by its keys).
    pub fn read(path: &Path) -> Result<Self> {
        let entries = parse_entries(path)?;
        let get = |key: &str, count: usize| -> Result<Vec<f64>> {
            let (line, v) = entries
                .get(key)
                .ok_or_else(|| Error::format(path, None, format!("missing key {key} (expected a KITTI calib file)")))?;
            if v.len() != count {
                return Err(line_error(path, *line, format!("{key}: expected {count} numbers, found {}", v.len())));
            }
            Ok(v.clone())
        };
        let projections = [
            rows_3x4(&get("P0", 12)?),
            rows_3x4(&get("P1", 12)?),
            rows_3x4(&get("P2", 12)?),
            rows_3x4(&get("P3", 12)?),
        ];
        let calib = if entries.contains_key("Tr_velo_to_cam") {
            let r = get("R0_rect", 9)?;
            Self {
                kind: KittiCalibKind::Object,
                projections,
                rectified_from_camera0: DMat3::from_cols_array_2d(&[
                    [r[0], r[1], r[2]],
                    [r[3], r[4], r[5]],
                    [r[6], r[7], r[8]],
                ])
                .transpose(),
                camera0_from_velodyne: affine_from_3x4(&get("Tr_velo_to_cam", 12)?),
                velodyne_from_imu: match entries.contains_key("Tr_imu_to_velo") {
                    true => Some(affine_from_3x4(&get("Tr_imu_to_velo", 12)?)),
                    false => None,
                },
            }
        } else {
            Self {
                kind: KittiCalibKind::Odometry,
                projections,
                rectified_from_camera0: DMat3::IDENTITY,
                camera0_from_velodyne: affine_from_3x4(&get("Tr", 12)?),
                velodyne_from_imu: None,
            }
        };
        let line_of = |key: &str| entries.get(key).map_or(0, |(line, _)| *line);
        for (i, p) in calib.projections.iter().enumerate() {
            if p[0][0] <= 0.0 || p[1][1] <= 0.0 || p[2][2] != 1.0 {
                return Err(line_error(
                    path,
                    line_of(&format!("P{i}")),
                    format!("P{i} is not a rectified projection K[I|t] (expected fx > 0, fy > 0, P[2][2] = 1)"),
                ));
            }
        }
        let mut rotations = vec![("R0_rect", calib.rectified_from_camera0)];
        let tr = if calib.kind == KittiCalibKind::Object { "Tr_velo_to_cam" } else { "Tr" };
        rotations.push((tr, calib.camera0_from_velodyne.matrix3));
        if let Some(m) = calib.velodyne_from_imu {
            rotations.push(("Tr_imu_to_velo", m.matrix3));
        }
        for (key, m) in rotations {
            // Printed with 7 digits, honest rotations are orthonormal to ~1e-6.
            let error =
                (m.transpose() * m - DMat3::IDENTITY).to_cols_array().iter().fold(0.0f64, |a, e| a.max(e.abs()));
            if error > ROTATION_TOLERANCE || m.determinant() < 0.0 {
                let message = format!(
                    "{key}: the 3x3 block is not a rotation (|R^T R - I| = {error:.3}, det {:.3})",
                    m.determinant()
                );
                return Err(line_error(path, line_of(key), message));
            }
        }
        Ok(calib)
    }

    /// `rectified_camera0_from_velodyne = R0_rect * Tr_velo_to_cam` (odometry: Tr).
    pub fn camera_from_velodyne(&self) -> DAffine3 {
        DAffine3::from_mat3(self.rectified_from_camera0) * self.camera0_from_velodyne
    }

    /// Intrinsics of rectified camera `camera` (0..=3) from the left 3x3 block of its P.
    pub fn intrinsics(&self, camera: usize) -> PinholeIntrinsics {
        let p = &self.projections[camera.min(3)];
        PinholeIntrinsics { fx_px: p[0][0], fy_px: p[1][1], cx_px: p[0][2], cy_px: p[1][2] }
    }

    /// Translation `t_i = K^-1 P_i[:,3]` of rectified camera i relative to rectified camera 0, in
    /// metres in the camera frame. (The common shortcut `P_i[0][3] / fx` ignores the small z and y
    /// terms that P2 and P3 of the object set carry: 0.0647 vs 0.0605 m for P2 of frame 000000.)
    pub fn camera_offset_m(&self, camera: usize) -> DVec3 {
        let p = &self.projections[camera.min(3)];
        let k = self.intrinsics(camera);
        let tz = p[2][3];
        DVec3::new((p[0][3] - k.cx_px * tz) / k.fx_px, (p[1][3] - k.cy_px * tz) / k.fy_px, tz)
    }

    /// `rectified_camera_i_from_velodyne`: camera i's offset after [`Self::camera_from_velodyne`];
    /// then `P_i * [X;1] == K * (this * X)` for every Velodyne point X.
    pub fn camera_i_from_velodyne(&self, camera: usize) -> DAffine3 {
        DAffine3::from_translation(self.camera_offset_m(camera)) * self.camera_from_velodyne()
    }
}
