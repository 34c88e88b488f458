//! A project's detections to observations: images matched, each image's synchronised scan (the
//! LiDAR points within +-window of its time, one streaming pass over the files for all images),
//! projected and associated on the chosen backend.

use glam::DVec3;
use serde::Serialize;

use super::associate::AssociationOptions;
use super::detections_load::LoadedDetections;
use super::matching::{match_detections, Warnings};
use super::observe::{observe_image, unsupported, ImageContext, Observation};
use crate::fusion::image_catalog::ImageCatalog;
use crate::gpu::ResolvedBackend;
use crate::io::{open_point_cloud, DEFAULT_CHUNK_POINTS};
use crate::kernels::project_points::ProjectPointsPipeline;
use crate::project::Project;
use crate::trajectory::Trajectory;
use crate::{Error, Result};

/// Settings of a project run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ObserveOptions {
    pub association: AssociationOptions,
    /// The synchronised scan of an image: points within this of its time, seconds (0.05 = one
    /// revolution of a 10 Hz LiDAR).
    pub sync_half_window_s: f64,
    /// Boxes below this confidence are skipped (counted).
    pub min_confidence: f64,
}

impl Default for ObserveOptions {
    fn default() -> Self {
        Self { association: AssociationOptions::default(), sync_half_window_s: 0.05, min_confidence: 0.0 }
    }
}

/// What a run observed.
#[derive(Debug, Clone, Default, Serialize)]
pub struct ObservationRun {
    /// One per kept detection, image by image (catalogue order), box order within an image.
    pub observations: Vec<Observation>,
    pub warnings: Warnings,
    /// Images with at least one detection.
    pub images_with_detections: usize,
    /// LiDAR points read into synchronisation windows.
    pub scan_points_read: u64,
}

/// Points of the project's LiDARs whose time (plus the LiDAR's clock offset) lies within
/// `half_window_s` of each of `times_s` (ascending), one list per time, in file order. One pass over
/// every file; memory holds the windows' points only.
pub fn synchronised_scans(project: &Project, times_s: &[f64], half_window_s: f64) -> Result<Vec<Vec<DVec3>>> {
    let mut out = vec![Vec::new(); times_s.len()];
    for lidar in &project.lidars {
        for path in &lidar.paths {
            let mut reader = open_point_cloud(path)?;
            while let Some(chunk) = reader.next_chunk(DEFAULT_CHUNK_POINTS)? {
                let times = chunk.gps_time_s.as_deref().ok_or_else(|| {
                    Error::format(path, None, "no GPS time: the synchronised scan of an image cannot be selected")
                })?;
                for (p, &t) in chunk.positions_m.iter().zip(times) {
                    let t = t + lidar.clock_offset_s;
                    let first = times_s.partition_point(|&ti| ti < t - half_window_s);
                    for (k, &ti) in times_s.iter().enumerate().skip(first) {
                        if ti > t + half_window_s {
                            break;
                        }
                        out[k].push(*p);
                    }
                }
            }
        }
    }
    Ok(out)
}

/// Observe every matched detection of `loaded` in `project`.
pub fn observe_project(
    project: &Project,
    trajectory: &Trajectory,
    loaded: &LoadedDetections,
    backend: ResolvedBackend<'_>,
    options: &ObserveOptions,
) -> Result<ObservationRun> {
    let lidar = project
        .lidars
        .first()
        .ok_or_else(|| Error::InvalidInput("the project has no LiDAR: detections need a scan to be placed".into()))?;
    let body_from_lidar = lidar.mounting.mounting().body_from_sensor();
    let catalog = ImageCatalog::from_project(project, trajectory)?;
    let mut run = ObservationRun::default();
    let matched = match_detections(&catalog, loaded, options.min_confidence, &mut run.warnings)?;
    run.images_with_detections = matched.len();
    // Windows in time order; `order[k]` is the catalogue index of the k-th window.
    let mut order: Vec<usize> = matched.keys().copied().collect();
    order.sort_by(|&a, &b| catalog.images[a].trajectory_time_s.total_cmp(&catalog.images[b].trajectory_time_s));
    let times: Vec<f64> = order.iter().map(|&i| catalog.images[i].trajectory_time_s).collect();
    let mut scans = synchronised_scans(project, &times, options.sync_half_window_s)?;
    run.scan_points_read = scans.iter().map(|s| s.len() as u64).sum();
    let pipeline = match backend.kernel_device() {
        Some(ctx) => Some((ctx, ProjectPointsPipeline::new(ctx)?)),
        None => None,
    };
    let gpu = pipeline.as_ref().map(|(ctx, p)| (*ctx, p));
    let mut by_image: Vec<(usize, Vec<Observation>)> = Vec::new();
    for (k, &index) in order.iter().enumerate() {
        let image = &catalog.images[index];
        let cam = &catalog.cameras[image.camera_index];
        let world_from_lidar = trajectory.world_from_body_at(image.trajectory_time_s)? * body_from_lidar;
        let ctx = ImageContext {
            camera_name: &cam.name,
            image: &image.image,
            time_s: image.trajectory_time_s,
            camera: &cam.camera,
            camera_from_world: image.camera_from_world,
            lidar_from_world: world_from_lidar.inverse(),
        };
        let detections = &matched[&index];
        let points = std::mem::take(&mut scans[k]);
        let obs = if points.is_empty() {
            run.warnings.images_without_scan.push(format!("{}/{}", cam.name, image.image));
            let reason = format!("no LiDAR point within {} s of the image time", options.sync_half_window_s);
            unsupported(&ctx, detections, &reason)
        } else {
            observe_image(gpu, &ctx, &points, detections, &options.association)?
        };
        by_image.push((index, obs));
    }
    by_image.sort_by_key(|(index, _)| *index);
    run.observations = by_image.into_iter().flat_map(|(_, o)| o).collect();
    Ok(run)
}
