//! Value checks of a loaded project, each error naming the TOML key.

use std::path::Path;

use super::sensor_spec::{CameraModelKind, CameraModelSpec, MountingSpec};
use super::trajectory_spec::FrameSpec;
use crate::{Error, Result};

/// LiDAR file formats a project may name.
pub const LIDAR_FORMATS: [&str; 5] = ["las", "laz", "ply", "pcd", "kitti_bin"];

pub(crate) struct Checker<'a> {
    pub path: &'a Path,
}

impl Checker<'_> {
    fn err(&self, key: &str, message: impl std::fmt::Display) -> Error {
        Error::Config { path: self.path.to_path_buf(), message: format!("{key}: {message}") }
    }

    pub fn finite(&self, key: &str, value: f64) -> Result<()> {
        match value.is_finite() {
            true => Ok(()),
            false => Err(self.err(key, format!("{value} is not a finite number"))),
        }
    }

    fn positive(&self, key: &str, value: f64) -> Result<()> {
        match value.is_finite() && value > 0.0 {
            true => Ok(()),
            false => Err(self.err(key, format!("{value} must be a positive number"))),
        }
    }

    pub fn unique_names<'n>(&self, key: &str, names: impl Iterator<Item = &'n str>) -> Result<()> {
        let mut seen = std::collections::BTreeSet::new();
        for (i, name) in names.enumerate() {
            if name.trim().is_empty() {
                return Err(self.err(&format!("{key}[{i}].name"), "must not be empty"));
            }
            if !seen.insert(name) {
                return Err(self.err(&format!("{key}[{i}].name"), format!("'{name}' is used twice")));
            }
        }
        Ok(())
    }

    pub fn date(&self, key: &str, date: &str) -> Result<()> {
        if date.is_empty() {
            return Ok(());
        }
        let parts: Vec<&str> = date.split('-').collect();
        let ok = parts.len() == 3
            && parts[0].len() == 4
            && parts.iter().all(|p| !p.is_empty() && p.bytes().all(|b| b.is_ascii_digit()))
            // A part that is not a number reads as 0, which fails the range: the whole date is reported.
            && (1..=12).contains(&parts[1].parse::<u32>().unwrap_or(0))
            && (1..=31).contains(&parts[2].parse::<u32>().unwrap_or(0));
        match ok {
            true => Ok(()),
            false => Err(self.err(key, format!("'{date}' is not a date YYYY-MM-DD"))),
        }
    }

    pub fn frame(&self, key: &str, frame: &FrameSpec) -> Result<()> {
        match *frame {
            FrameSpec::Utm { zone, .. } if !(1..=60).contains(&zone) => {
                Err(self.err(&format!("{key}.zone"), format!("UTM zone {zone} is not in 1..=60")))
            }
            FrameSpec::LocalEnu { origin_lat_deg, origin_lon_deg, origin_height_m } => {
                if !(origin_lat_deg.is_finite() && origin_lat_deg.abs() <= 90.0) {
                    return Err(
                        self.err(&format!("{key}.origin_lat_deg"), format!("{origin_lat_deg} is not in [-90, 90]"))
                    );
                }
                if !(origin_lon_deg.is_finite() && origin_lon_deg.abs() <= 180.0) {
                    return Err(
                        self.err(&format!("{key}.origin_lon_deg"), format!("{origin_lon_deg} is not in [-180, 180]"))
                    );
                }
                self.finite(&format!("{key}.origin_height_m"), origin_height_m)
            }
            _ => Ok(()),
        }
    }

    pub fn lidar_format(&self, key: &str, format: &str) -> Result<()> {
        match LIDAR_FORMATS.contains(&format) {
            true => Ok(()),
            false => Err(self.err(key, format!("'{format}' is not one of {}", LIDAR_FORMATS.join(", ")))),
        }
    }

    pub fn mounting(&self, key: &str, m: &MountingSpec) -> Result<()> {
        for (name, values) in [("lever_arm_m", &m.lever_arm_m[..]), ("boresight_rad", &m.boresight_rad[..])] {
            for (i, v) in values.iter().enumerate() {
                self.finite(&format!("{key}.{name}[{i}]"), *v)?;
            }
        }
        if m.base_rotation_xyzw.is_some() && m.view_in_body.is_some() {
            return Err(self.err(key, "give base_rotation_xyzw or view_in_body, not both"));
        }
        if let Some(q) = m.base_rotation_xyzw {
            let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
            if !norm.is_finite() || (norm - 1.0).abs() > 1e-6 {
                return Err(self.err(
                    &format!("{key}.base_rotation_xyzw"),
                    format!("norm {norm} is not 1 (expected a unit quaternion)"),
                ));
            }
        }
        if let Some(v) = m.view_in_body {
            let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            if !norm.is_finite() || norm < 1e-9 {
                return Err(self.err(&format!("{key}.view_in_body"), "must be a non-zero finite direction"));
            }
        }
        Ok(())
    }

    pub fn camera_model(&self, key: &str, m: &CameraModelSpec) -> Result<()> {
        self.positive(&format!("{key}.fx"), m.fx)?;
        self.positive(&format!("{key}.fy"), m.fy)?;
        self.finite(&format!("{key}.cx"), m.cx)?;
        self.finite(&format!("{key}.cy"), m.cy)?;
        if m.width == 0 {
            return Err(self.err(&format!("{key}.width"), "must be positive"));
        }
        if m.height == 0 {
            return Err(self.err(&format!("{key}.height"), "must be positive"));
        }
        let allowed: &[usize] = match m.model {
            CameraModelKind::Pinhole => &[0, 4, 5, 8],
            CameraModelKind::Fisheye => &[0, 4],
            CameraModelKind::Equirectangular => &[0],
        };
        if !allowed.contains(&m.distortion.len()) {
            return Err(self.err(
                &format!("{key}.distortion"),
                format!("{} coefficients; a {:?} model takes {allowed:?}", m.distortion.len(), m.model),
            ));
        }
        for (i, v) in m.distortion.iter().enumerate() {
            self.finite(&format!("{key}.distortion[{i}]"), *v)?;
        }
        Ok(())
    }
}
