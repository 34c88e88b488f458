//! The project TOML: datasets, the trajectory, LiDARs and cameras with their mounting; loaded with
//! paths resolved against the TOML's folder and every value checked, and written back atomically.
//!
//! ```toml
//! [[datasets]]
//! name = "corridor-A"
//! platform = "van-1"
//! date = "2024-05-01"
//!
//! [trajectory]
//! path = "sbet_mission1.out"
//! format = "sbet"                  # sbet | tum | kitti | euroc | csv
//! frame = { kind = "utm", zone = 10, north = true }   # as_stored | local_enu | ecef | utm
//!
//! [[lidars]]
//! name = "front"
//! paths = ["scans/*.laz"]           # files or globs ('*', '?' in the file name only)
//! format = "laz"
//! clock_offset_s = 0.0              # sensor time + offset = trajectory time
//! mounting = { lever_arm_m = [1.2, 0.0, -1.8], boresight_rad = [0.0, 0.0, 0.0] }
//!
//! [[cameras]]
//! name = "cam0"
//! images = "images/cam0"
//! timestamps = "images/cam0_times.csv"   # lines: image name, time_s
//! model = { model = "pinhole", fx = 1000.0, fy = 1000.0, cx = 960.0, cy = 600.0, distortion = [], width = 1920, height = 1200 }
//! mounting = { lever_arm_m = [1.5, 0.0, -1.9], boresight_rad = [0.0, 0.0, 0.0], view_in_body = [1.0, 0.0, 0.0] }
//! ```

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::glob::expand;
use super::image_times::ImageTime;
use super::image_times::{check_image_folder, read_image_times};
pub use super::sensor_spec::{CameraModelKind, CameraModelSpec, MountingSpec};
pub use super::trajectory_spec::{FrameSpec, SbetHeadingSpec, TrajectorySpec};
use crate::trajectory::text::write_atomic;
use crate::{Error, Result};

/// A whole project file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Project {
    /// Datasets (acquisitions) this project covers.
    #[serde(default)]
    pub datasets: Vec<Dataset>,
    /// The platform trajectory.
    pub trajectory: TrajectorySpec,
    /// LiDAR sensors.
    #[serde(default)]
    pub lidars: Vec<LidarSpec>,
    /// Cameras.
    #[serde(default)]
    pub cameras: Vec<CameraSpec>,
}

/// One acquisition.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Dataset {
    /// Name, unique in the project.
    pub name: String,
    /// Platform (vehicle, UAV, tractor...).
    #[serde(default)]
    pub platform: String,
    /// Acquisition date, ISO 8601 (YYYY-MM-DD).
    #[serde(default)]
    pub date: String,
}

/// One LiDAR.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct LidarSpec {
    /// Name, unique among the LiDARs.
    pub name: String,
    /// Point files or globs (`*`, `?` in the file-name part); expanded and sorted on load.
    pub paths: Vec<PathBuf>,
    /// File format: las, laz, ply, pcd or kitti_bin.
    pub format: String,
    /// `body_from_lidar`.
    pub mounting: MountingSpec,
    /// Added to the sensor's timestamps to get trajectory time, seconds.
    #[serde(default)]
    pub clock_offset_s: f64,
}

/// One camera.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSpec {
    /// Name, unique among the cameras.
    pub name: String,
    /// Camera model and intrinsics.
    pub model: CameraModelSpec,
    /// Folder of the images.
    pub images: PathBuf,
    /// Text file of `image name, time_s` lines.
    pub timestamps: PathBuf,
    /// `body_from_camera` (camera x right, y down, z forward).
    pub mounting: MountingSpec,
    /// Added to image timestamps to get trajectory time, seconds.
    #[serde(default)]
    pub clock_offset_s: f64,
    /// Optional mask image (non-zero = usable pixel).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mask: Option<PathBuf>,
}

impl CameraSpec {
    /// Read the camera's timestamp list (times as stored, without the clock offset), checked
    /// against its image folder (see [`check_image_folder`]).
    pub fn read_image_times(&self) -> Result<Vec<ImageTime>> {
        let times = read_image_times(&self.timestamps)?;
        check_image_folder(&self.timestamps, &self.images, &times)?;
        Ok(times)
    }
}

fn config(path: &Path, message: impl Into<String>) -> Error {
    Error::Config { path: path.to_path_buf(), message: message.into() }
}

impl Project {
    /// Parse, resolve relative paths against the TOML's folder, expand LiDAR globs and validate
    /// (missing files and bad values are errors naming the TOML key).
    pub fn load(path: &Path) -> Result<Self> {
        let text = crate::trajectory::text::read_text(path)?;
        let mut project: Project = toml::from_str(&text).map_err(|e| config(path, e.to_string()))?;
        let base = path.parent().unwrap_or(Path::new("")).to_path_buf();
        project.resolve_and_check(path, &base)?;
        Ok(project)
    }

    fn resolve_and_check(&mut self, toml_path: &Path, base: &Path) -> Result<()> {
        let resolve = |p: &Path| {
            if p.is_absolute() {
                p.to_path_buf()
            } else {
                base.join(p)
            }
        };
        let must_exist = |key: &str, p: &Path, dir: bool| -> Result<()> {
            let ok = if dir { p.is_dir() } else { p.is_file() };
            match ok {
                true => Ok(()),
                false => Err(config(
                    toml_path,
                    format!("{key}: {} {} does not exist", if dir { "folder" } else { "file" }, p.display()),
                )),
            }
        };
        let check = super::validate::Checker { path: toml_path };
        check.unique_names("datasets", self.datasets.iter().map(|d| d.name.as_str()))?;
        for (i, d) in self.datasets.iter().enumerate() {
            check.date(&format!("datasets[{i}].date"), &d.date)?;
        }
        let t = &mut self.trajectory;
        t.path = resolve(&t.path);
        must_exist("trajectory.path", &t.path, false)?;
        if let Some(tp) = &mut t.times_path {
            *tp = resolve(tp);
            must_exist("trajectory.times_path", tp, false)?;
        }
        if let Some(ap) = &mut t.accuracy_path {
            *ap = resolve(ap);
            must_exist("trajectory.accuracy_path", ap, false)?;
        }
        check.frame("trajectory.frame", &t.frame)?;
        check.unique_names("lidars", self.lidars.iter().map(|l| l.name.as_str()))?;
        for (i, lidar) in self.lidars.iter_mut().enumerate() {
            let key = format!("lidars[{i}]");
            let mut files = Vec::new();
            for (j, p) in lidar.paths.iter().enumerate() {
                let matched = expand(&resolve(p)).map_err(|e| config(toml_path, format!("{key}.paths[{j}]: {e}")))?;
                if matched.is_empty() {
                    return Err(config(
                        toml_path,
                        format!("{key}.paths[{j}]: no file matches {}", resolve(p).display()),
                    ));
                }
                files.extend(matched);
            }
            if files.is_empty() {
                return Err(config(toml_path, format!("{key}.paths: expected at least one file")));
            }
            lidar.paths = files;
            check.lidar_format(&format!("{key}.format"), &lidar.format)?;
            check.mounting(&format!("{key}.mounting"), &lidar.mounting)?;
            check.finite(&format!("{key}.clock_offset_s"), lidar.clock_offset_s)?;
        }
        check.unique_names("cameras", self.cameras.iter().map(|c| c.name.as_str()))?;
        for (i, camera) in self.cameras.iter_mut().enumerate() {
            let key = format!("cameras[{i}]");
            camera.images = resolve(&camera.images);
            must_exist(&format!("{key}.images"), &camera.images, true)?;
            camera.timestamps = resolve(&camera.timestamps);
            must_exist(&format!("{key}.timestamps"), &camera.timestamps, false)?;
            if let Some(mask) = &mut camera.mask {
                *mask = resolve(mask);
                must_exist(&format!("{key}.mask"), mask, false)?;
            }
            check.camera_model(&format!("{key}.model"), &camera.model)?;
            check.mounting(&format!("{key}.mounting"), &camera.mounting)?;
            check.finite(&format!("{key}.clock_offset_s"), camera.clock_offset_s)?;
        }
        Ok(())
    }

    /// Write the project as TOML atomically; paths under the TOML's folder are written relative
    /// to it. The writer does not require the referenced files to exist yet.
    pub fn save(&self, path: &Path) -> Result<()> {
        let base = path.parent().unwrap_or(Path::new(""));
        // Where a path cannot be made absolute (no current directory) it is written as given.
        let base_abs = std::path::absolute(base).unwrap_or_else(|_| base.to_path_buf());
        let relative = |p: &Path| -> PathBuf {
            let abs = std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
            abs.strip_prefix(&base_abs).map(Path::to_path_buf).unwrap_or_else(|_| p.to_path_buf())
        };
        let mut out = self.clone();
        out.trajectory.path = relative(&out.trajectory.path);
        out.trajectory.times_path = out.trajectory.times_path.as_deref().map(relative);
        out.trajectory.accuracy_path = out.trajectory.accuracy_path.as_deref().map(relative);
        for lidar in &mut out.lidars {
            lidar.paths = lidar.paths.iter().map(|p| relative(p)).collect();
        }
        for camera in &mut out.cameras {
            camera.images = relative(&camera.images);
            camera.timestamps = relative(&camera.timestamps);
            camera.mask = camera.mask.as_deref().map(relative);
        }
        let text = toml::to_string(&out).map_err(|e| config(path, format!("cannot serialise project: {e}")))?;
        write_atomic(path, |w| w.write_all(text.as_bytes()))
    }
}
