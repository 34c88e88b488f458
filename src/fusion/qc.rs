//! Calibration QC: check points backprojected through the delivered project versus their pixels
//! under the true calibration (and trajectory), summarised per image and per camera.

use std::collections::BTreeMap;
use std::path::Path;

use glam::{DVec2, DVec3};
use serde::{Deserialize, Serialize};

use super::backproject::{backproject_in, BackprojectOptions};
use super::image_catalog::ImageCatalog;
use crate::project::{MountingSpec, Project};
use crate::trajectory::{read_trajectory, ReadOptions, Trajectory, TrajectoryFormat};
use crate::{Error, Result};

/// A 3D point whose true position is known.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CheckPoint {
    /// Label for reports.
    pub name: String,
    /// Position, mapping frame.
    pub point_in_world: DVec3,
}

/// QC settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QcOptions {
    /// Only images within this distance of a check point are compared, metres.
    pub max_range_m: f64,
}

impl Default for QcOptions {
    fn default() -> Self {
        Self { max_range_m: 60.0 }
    }
}

/// Disagreement in one image.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ImageQc {
    pub camera: String,
    pub image: String,
    /// Check points seen in this image by both the delivered and the true model.
    pub check_points: usize,
    /// Mean pixel distance delivered vs true, pixels.
    pub mean_error_px: f64,
    /// Largest pixel distance, pixels.
    pub max_error_px: f64,
}

/// Disagreement over all images of one camera.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CameraQc {
    pub camera: String,
    /// Images with at least one compared check point.
    pub images: usize,
    /// Compared (check point, image) pairs.
    pub observations: usize,
    pub mean_error_px: f64,
    pub max_error_px: f64,
}

/// The QC report (written as JSON by [`QcReport::write_json`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct QcReport {
    /// Check points given.
    pub check_points: usize,
    /// Check points seen by at least one delivered image.
    pub check_points_seen: usize,
    /// Compared (check point, image) pairs.
    pub observations: usize,
    /// Pairs the delivered model puts in an image where the true model does not.
    pub outside_true_image: usize,
    pub mean_error_px: f64,
    pub max_error_px: f64,
    pub cameras: Vec<CameraQc>,
    pub images: Vec<ImageQc>,
}

impl QcReport {
    /// Write the report as pretty JSON, atomically.
    pub fn write_json(&self, path: &Path) -> Result<()> {
        let text = serde_json::to_string_pretty(self).map_err(|e| Error::InvalidInput(format!("QC report: {e}")))?;
        crate::io::write_atomically(path, |f| {
            std::io::Write::write_all(f, text.as_bytes()).map_err(|e| Error::io(path, e))
        })
    }
}

#[derive(Default)]
struct Acc {
    count: usize,
    sum_px: f64,
    max_px: f64,
}

impl Acc {
    fn add(&mut self, error_px: f64) {
        self.count += 1;
        self.sum_px += error_px;
        self.max_px = self.max_px.max(error_px);
    }

    fn mean_px(&self) -> f64 {
        if self.count == 0 {
            0.0
        } else {
            self.sum_px / self.count as f64
        }
    }
}

/// One check point seen in one image by both the delivered and the true model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct QcPair {
    /// Index into the catalogues' images (the same in both).
    pub image_index: usize,
    /// The check point's pixel under the true calibration and trajectory.
    pub true_px: DVec2,
    /// Its pixel backprojected through the delivered project.
    pub backprojected_px: DVec2,
}

/// The (check point, image) pairs of a QC comparison, in check-point then distance order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct QcPairs {
    /// Pairs both models see.
    pub pairs: Vec<QcPair>,
    /// Check points seen by at least one delivered image.
    pub check_points_seen: usize,
    /// Delivered hits the true model puts outside its image (not paired).
    pub outside_true_image: usize,
}

/// Every (check point, image) pair the delivered and the true catalogues (same project images,
/// different poses) both see.
pub fn qc_pairs(
    delivered: &ImageCatalog,
    truth: &ImageCatalog,
    check_points: &[CheckPoint],
    options: &QcOptions,
) -> Result<QcPairs> {
    let same = delivered.images.len() == truth.images.len()
        && delivered
            .images
            .iter()
            .zip(&truth.images)
            .all(|(a, b)| a.image == b.image && a.camera_index == b.camera_index);
    if !same {
        return Err(Error::InvalidInput("QC: delivered and true catalogues list different images".into()));
    }
    let bp = BackprojectOptions { max_range_m: options.max_range_m, ..Default::default() };
    let mut out = QcPairs::default();
    for check in check_points {
        let result = backproject_in(delivered, check.point_in_world, &bp)?;
        out.check_points_seen += usize::from(!result.hits.is_empty());
        for hit in &result.hits {
            let image = &truth.images[hit.image_index];
            let mut camera = truth.cameras[image.camera_index].camera;
            camera.max_range_m = options.max_range_m;
            // A rejected true projection is a counted outcome (outside the true image), not an error.
            match camera.project(image.camera_from_world.transform_point(check.point_in_world)) {
                Ok(true_point) => out.pairs.push(QcPair {
                    image_index: hit.image_index,
                    true_px: true_point.pixel,
                    backprojected_px: hit.pixel,
                }),
                Err(_) => out.outside_true_image += 1,
            }
        }
    }
    Ok(out)
}

/// Compare the delivered and true catalogues (same project images, different poses) on `check_points`.
pub fn calibration_qc(
    delivered: &ImageCatalog,
    truth: &ImageCatalog,
    check_points: &[CheckPoint],
    options: &QcOptions,
) -> Result<QcReport> {
    let QcPairs { pairs, check_points_seen: seen, outside_true_image } =
        qc_pairs(delivered, truth, check_points, options)?;
    let mut per_image: BTreeMap<usize, Acc> = BTreeMap::new();
    for pair in &pairs {
        per_image.entry(pair.image_index).or_default().add(pair.true_px.distance(pair.backprojected_px));
    }
    let mut per_camera: BTreeMap<usize, (usize, Acc)> = BTreeMap::new();
    let mut all = Acc::default();
    let mut images = Vec::new();
    for (&index, acc) in &per_image {
        let image = &delivered.images[index];
        let entry = per_camera.entry(image.camera_index).or_default();
        entry.0 += 1;
        entry.1.count += acc.count;
        entry.1.sum_px += acc.sum_px;
        entry.1.max_px = entry.1.max_px.max(acc.max_px);
        all.count += acc.count;
        all.sum_px += acc.sum_px;
        all.max_px = all.max_px.max(acc.max_px);
        images.push(ImageQc {
            camera: delivered.cameras[image.camera_index].name.clone(),
            image: image.image.clone(),
            check_points: acc.count,
            mean_error_px: acc.mean_px(),
            max_error_px: acc.max_px,
        });
    }
    let cameras = per_camera
        .iter()
        .map(|(&ci, (n_images, acc))| CameraQc {
            camera: delivered.cameras[ci].name.clone(),
            images: *n_images,
            observations: acc.count,
            mean_error_px: acc.mean_px(),
            max_error_px: acc.max_px,
        })
        .collect();
    Ok(QcReport {
        check_points: check_points.len(),
        check_points_seen: seen,
        observations: all.count,
        outside_true_image,
        mean_error_px: all.mean_px(),
        max_error_px: all.max_px,
        cameras,
        images,
    })
}

/// `project` with each camera's mounting replaced by the one named in `mountings`; a camera
/// without one is an error.
pub fn with_camera_mountings(project: &Project, mountings: &[(String, MountingSpec)]) -> Result<Project> {
    let mut out = project.clone();
    for camera in &mut out.cameras {
        let (_, m) = mountings
            .iter()
            .find(|(name, _)| *name == camera.name)
            .ok_or_else(|| Error::InvalidInput(format!("no true calibration for camera {}", camera.name)))?;
        camera.mounting = *m;
    }
    Ok(out)
}

#[derive(Deserialize)]
struct SensorTruth {
    name: String,
    mounting: MountingSpec,
}

/// The simulator's `ground_truth/calibration_true.json`: sensor name and mounting.
pub fn read_true_calibration(path: &Path) -> Result<Vec<(String, MountingSpec)>> {
    let sensors: Vec<SensorTruth> = read_json(path)?;
    Ok(sensors.into_iter().map(|s| (s.name, s.mounting)).collect())
}

#[derive(Deserialize)]
struct LaneStrip {
    x_start_m: f64,
    x_end_m: f64,
    y_center_m: f64,
    width_m: f64,
    dash_period_m: f64,
    dash_length_m: f64,
    role: String,
}

/// Corners of every painted dash (solid lines: their two ends) of the simulator's
/// `ground_truth/lanes.json` (`[corridor config, [strips]]`), on the ground plane z = 0.
pub fn lane_dash_corners(path: &Path) -> Result<Vec<CheckPoint>> {
    let (_config, strips): (serde_json::Value, Vec<LaneStrip>) = read_json(path)?;
    let mut out = Vec::new();
    for (si, s) in strips.iter().enumerate() {
        let mut dashes = Vec::new();
        if s.dash_period_m > 0.0 && s.dash_length_m > 0.0 {
            let mut x0 = s.x_start_m;
            while x0 < s.x_end_m {
                dashes.push((x0, (x0 + s.dash_length_m).min(s.x_end_m)));
                x0 += s.dash_period_m;
            }
        } else {
            dashes.push((s.x_start_m, s.x_end_m));
        }
        for (di, (x0, x1)) in dashes.into_iter().enumerate() {
            for (ci, (x, side)) in [(x0, -1.0), (x0, 1.0), (x1, -1.0), (x1, 1.0)].into_iter().enumerate() {
                out.push(CheckPoint {
                    name: format!("{}_{si}/dash{di}/corner{ci}", s.role),
                    point_in_world: DVec3::new(x, s.y_center_m + side * 0.5 * s.width_m, 0.0),
                });
            }
        }
    }
    Ok(out)
}

/// A user's check-point list: a JSON array of `{"name": ..., "point_in_world": [x, y, z]}`.
pub fn read_check_points(path: &Path) -> Result<Vec<CheckPoint>> {
    read_json(path)
}

fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    serde_json::from_str(&text).map_err(|e| Error::format(path, None, e.to_string()))
}

/// The delivered and true catalogues of a simulated dataset and its lane-dash corners, from
/// `ground_truth/` beside the project (true calibration, true trajectory, lanes; no corners when
/// the scene has no lanes.json).
pub fn sim_qc_inputs(project_path: &Path) -> Result<(ImageCatalog, ImageCatalog, Vec<CheckPoint>)> {
    let project = Project::load(project_path)?;
    let dir = project_path.parent().unwrap_or_else(|| Path::new(".")).join("ground_truth");
    let delivered_trajectory = super::sensors::project_trajectory(&project)?;
    let true_trajectory: Trajectory =
        read_trajectory(&dir.join("trajectory_true.tum"), TrajectoryFormat::Tum, &ReadOptions::default())?;
    let true_project = with_camera_mountings(&project, &read_true_calibration(&dir.join("calibration_true.json"))?)?;
    let delivered = ImageCatalog::from_project(&project, &delivered_trajectory)?;
    let truth = ImageCatalog::from_project(&true_project, &true_trajectory)?;
    // Only the corridor scene paints lane dashes (lanes.json); other scenes have no such points.
    let lanes = dir.join("lanes.json");
    let corners = if lanes.is_file() { lane_dash_corners(&lanes)? } else { Vec::new() };
    Ok((delivered, truth, corners))
}

/// QC of a simulated dataset: the delivered project against `ground_truth/` beside it (true
/// calibration, true trajectory), on the lane-dash corners.
pub fn sim_calibration_qc(project_path: &Path, options: &QcOptions) -> Result<QcReport> {
    let (delivered, truth, check_points) = sim_qc_inputs(project_path)?;
    if check_points.is_empty() {
        return Err(Error::InvalidInput(format!(
            "{}: the simulated dataset has no lane-dash check points (only the corridor scene paints them): give a \
             check-point file (--check-points)",
            project_path.display()
        )));
    }
    calibration_qc(&delivered, &truth, &check_points, options)
}
