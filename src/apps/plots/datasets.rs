//! The datasets of a plot trial: one project file per date and platform, all in one mapping frame.

use std::path::{Path, PathBuf};

use crate::fusion::sensors::project_trajectory;
use crate::geometry::geodesy::MappingFrame;
use crate::project::{FrameSpec, Project};
use crate::trajectory::{Trajectory, TrajectoryFormat};
use crate::{Error, Result};

/// One dataset (a date and a platform) of a trial.
#[derive(Debug, Clone)]
pub struct PlotDataset {
    /// Dataset name (the project's first dataset, else the project file's folder name).
    pub name: String,
    /// Survey date, ISO 8601 (the name when the project gives none).
    pub date: String,
    /// Platform (empty when the project gives none).
    pub platform: String,
    pub project_path: PathBuf,
    pub project: Project,
    pub trajectory: Trajectory,
}

impl PlotDataset {
    /// Every LiDAR file of the dataset.
    pub fn lidar_files(&self) -> Vec<PathBuf> {
        self.project.lidars.iter().flat_map(|l| l.paths.iter().cloned()).collect()
    }
}

fn describe(frame: &FrameSpec) -> String {
    match frame {
        FrameSpec::AsStored => "as_stored (an SBET's: local ENU about its first record)".into(),
        FrameSpec::LocalEnu { origin_lat_deg, origin_lon_deg, origin_height_m } => {
            format!("local_enu about {origin_lat_deg} deg, {origin_lon_deg} deg, {origin_height_m} m")
        }
        FrameSpec::Ecef => "ecef".into(),
        FrameSpec::Utm { zone, north } => format!("utm zone {zone}{}", if *north { "N" } else { "S" }),
    }
}

/// Loads the projects and checks they share one mapping frame: equal `[trajectory] frame`, and no
/// two SBET trajectories "as stored" (each is then a local ENU about its own first record).
/// Returns the datasets and their mapping frame (None when it is "as stored").
pub fn load_datasets(paths: &[PathBuf]) -> Result<(Vec<PlotDataset>, Option<MappingFrame>)> {
    let mut out: Vec<PlotDataset> = Vec::with_capacity(paths.len());
    for path in paths {
        let project = Project::load(path)?;
        if let Some(first) = out.first() {
            let (a, b) = (&first.project.trajectory, &project.trajectory);
            // An SBET read "as stored" is a local ENU about its own first record: a frame of its own.
            let own_origin = |t: &crate::project::TrajectorySpec| {
                t.frame == FrameSpec::AsStored && t.format == TrajectoryFormat::Sbet
            };
            if a.frame != b.frame || own_origin(a) || own_origin(b) {
                return Err(Error::InvalidInput(format!(
                    "{} and {} are in different mapping frames ({} vs {}): datasets of a trial must share one \
                     (set the same [trajectory] frame in both)",
                    first.project_path.display(),
                    path.display(),
                    describe(&a.frame),
                    describe(&b.frame)
                )));
            }
        }
        let trajectory = project_trajectory(&project)?;
        let folder = path.parent().and_then(Path::file_name).map(|n| n.to_string_lossy().into_owned());
        let name = project
            .datasets
            .first()
            .map(|d| d.name.clone())
            .filter(|n| !n.is_empty())
            .or(folder)
            .unwrap_or_else(|| path.display().to_string());
        let dataset = project.datasets.first();
        let date = dataset.map(|d| d.date.clone()).filter(|d| !d.is_empty()).unwrap_or_else(|| name.clone());
        let platform = dataset.map(|d| d.platform.clone()).unwrap_or_default();
        if out.iter().any(|d| d.name == name) {
            return Err(Error::InvalidInput(format!("{}: dataset name '{name}' is given twice", path.display())));
        }
        out.push(PlotDataset { name, date, platform, project_path: path.clone(), project, trajectory });
    }
    let frame = out.first().and_then(|d| d.project.trajectory.frame.mapping_frame());
    Ok((out, frame))
}
