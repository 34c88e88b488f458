//! A scan sequence from a georay project file: one `kitti_bin` LiDAR's scans, its mounting as
//! `body_from_lidar`, its clock offset, and the `times.txt` (+ `sequence.json`, `imu.csv`) of the
//! KITTI-style folder its scans live in (`SEQ/velodyne/*.bin` or `SEQ/*.bin`).

use std::path::{Path, PathBuf};

use super::sequence::KittiSequence;
use crate::project::{LidarSpec, Project};
use crate::{Error, Result};

/// Largest disagreement allowed between the project's mounting and `sequence.json`'s
/// `body_from_lidar`: metres and radians.
const MOUNTING_TOLERANCE: f64 = 1e-6;

/// The LiDAR of `project` named `name`, or its only one.
fn pick_lidar<'p>(project: &'p Project, name: Option<&str>, bad: &dyn Fn(String) -> Error) -> Result<&'p LidarSpec> {
    let names = project.lidars.iter().map(|l| l.name.as_str()).collect::<Vec<_>>().join(", ");
    match (name, project.lidars.as_slice()) {
        (Some(n), lidars) => lidars
            .iter()
            .find(|l| l.name == n)
            .ok_or_else(|| bad(format!("no LiDAR named {n:?} in [[lidars]] (it has: {names})"))),
        (None, [one]) => Ok(one),
        (None, []) => Err(bad("no [[lidars]] entry: odometry needs one LiDAR's scans".into())),
        (None, _) => Err(bad(format!("several LiDARs ({names}): name one (--lidar)"))),
    }
}

/// Scan `k` of `times.txt` for each file: by its numeric name (`000012.bin` is scan 12) when every
/// file has one below `count` (files missing in between are skipped scans), else in glob order,
/// one file per time.
fn scan_files(files: &[PathBuf], count: usize, bad: &dyn Fn(String) -> Error) -> Result<Vec<PathBuf>> {
    let numbered: Option<Vec<usize>> =
        files.iter().map(|f| f.file_stem()?.to_str()?.parse::<usize>().ok().filter(|&k| k < count)).collect();
    match numbered {
        Some(ks) => {
            let folder = files[0].parent().unwrap_or(Path::new(""));
            let mut out: Vec<PathBuf> = (0..count).map(|k| folder.join(format!("{k:06}.bin"))).collect();
            for (k, f) in ks.into_iter().zip(files) {
                out[k] = f.clone();
            }
            Ok(out)
        }
        None if files.len() == count => Ok(files.to_vec()),
        None => Err(bad(format!(
            "{} scan files for {count} times in times.txt (name them NNNNNN.bin by scan number, or list one per time)",
            files.len()
        ))),
    }
}

impl KittiSequence {
    /// The sequence of a project file's LiDAR (`lidar` names it; None = the only one). Its scans
    /// must be `kitti_bin`; `times.txt` (one sweep-start time per scan) is looked for in the scans'
    /// folder's parent, then in the folder itself, with `sequence.json` and `imu.csv` beside it.
    /// `body_from_lidar` is the project's mounting (where `sequence.json` gives one too, the two
    /// must agree, and that exact one is kept); the LiDAR's `clock_offset_s` is added to
    /// `time_origin_s` (scan times in the IMU's time base).
    pub fn from_project(toml_path: &Path, lidar: Option<&str>) -> Result<Self> {
        let project = Project::load(toml_path)?;
        let bad = |message: String| Error::Config { path: toml_path.to_path_buf(), message };
        let spec = pick_lidar(&project, lidar, &bad)?;
        if spec.format != "kitti_bin" {
            return Err(bad(format!(
                "LiDAR {:?}: odometry reads kitti_bin scans of a KITTI-style sequence, not {}",
                spec.name, spec.format
            )));
        }
        let scans_dir = spec.paths.first().and_then(|p| p.parent()).unwrap_or(Path::new("")).to_path_buf();
        let dir = [scans_dir.parent(), Some(scans_dir.as_path())]
            .into_iter()
            .flatten()
            .find(|d| d.join("times.txt").is_file())
            .map(Path::to_path_buf)
            .ok_or_else(|| {
                bad(format!(
                    "LiDAR {:?}: no times.txt (one sweep-start time per scan) in {} or its parent",
                    spec.name,
                    scans_dir.display()
                ))
            })?;
        let mut seq = Self::with_times(&dir, &dir.join("times.txt"))?;
        seq.scan_files = scan_files(&spec.paths, seq.times_s.len(), &bad)?;
        let body_from_lidar = spec.mounting.mounting().body_from_sensor();
        if let Some(known) = seq.info.body_from_lidar {
            let d = known.inverse() * body_from_lidar;
            let (m, rad) = (d.translation.length(), d.rotation.angle_between(glam::DQuat::IDENTITY));
            if m > MOUNTING_TOLERANCE || rad > MOUNTING_TOLERANCE {
                return Err(bad(format!(
                    "LiDAR {:?}: its mounting and body_from_lidar in {} disagree by {m:.3e} m and {:.3e} deg",
                    spec.name,
                    dir.join("sequence.json").display(),
                    rad.to_degrees()
                )));
            }
        } else {
            seq.info.body_from_lidar = Some(body_from_lidar);
        }
        seq.info.time_origin_s += spec.clock_offset_s;
        Ok(seq)
    }

    /// [`Self::from_project`] for a file, [`Self::open`] for a folder.
    pub fn open_input(path: &Path, lidar: Option<&str>) -> Result<Self> {
        if path.is_file() {
            Self::from_project(path, lidar)
        } else {
            Self::open(path)
        }
    }
}
