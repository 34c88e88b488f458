//! A project's detections to observations: images matched, each image's synchronised scan (the
//! LiDAR points within +-window of its time, one streaming pass over the files for all images,
//! each window associated and dropped as soon as the files move past it), projected and
//! associated on the chosen backend.

use serde::Serialize;

use super::associate::AssociationOptions;
use super::detections::Detection;
use super::detections_load::LoadedDetections;
use super::matching::{match_detections, Warnings};
use super::observe::{observe_image, unsupported, ImageContext, Observation};
use super::sync_scans::{for_each_synchronised_scan, ScanWindow, SyncStats};
use crate::fusion::image_catalog::ImageCatalog;
use crate::gpu::ResolvedBackend;
use crate::io::DEFAULT_CHUNK_POINTS;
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
    /// Beyond the rule: a detection the synchronised scan does not support is placed from the
    /// points within this of the image time (several scans of the static scene, georeferenced by
    /// the trajectory: small objects far away get enough beams); 0 = off.
    pub support_half_window_s: f64,
}

impl Default for ObserveOptions {
    fn default() -> Self {
        Self {
            association: AssociationOptions::default(),
            sync_half_window_s: 0.05,
            min_confidence: 0.0,
            support_half_window_s: 0.25,
        }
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
    /// How the windows were read (peak points held at once, time-order fallback).
    pub sync: SyncStats,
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
    let pipeline = match backend.kernel_device() {
        Some(ctx) => Some((ctx, ProjectPointsPipeline::new(ctx)?)),
        None => None,
    };
    let gpu = pipeline.as_ref().map(|(ctx, p)| (*ctx, p));
    // Per window: the observations and whether it had no scan (a window visited twice, after a
    // time-order fallback, is replaced).
    let mut by_window: Vec<Option<(Vec<Observation>, bool)>> = vec![None; order.len()];
    let (sync_s, support_s) = (options.sync_half_window_s, options.support_half_window_s.max(0.0));
    let visit = |k: usize, window: ScanWindow| -> Result<()> {
        let index = order[k];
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
        let points = window.within(image.trajectory_time_s, sync_s);
        let mut obs = if points.is_empty() {
            let reason = format!("no LiDAR point within {sync_s} s of the image time");
            unsupported(&ctx, detections, &reason)
        } else {
            observe_image(gpu, &ctx, &points, detections, &options.association)?
        };
        for o in obs.iter_mut().filter(|o| o.raw.is_some()) {
            o.support_window_s = Some(sync_s);
        }
        let retry: Vec<usize> = (0..obs.len()).filter(|&i| obs[i].raw.is_none()).collect();
        if support_s > sync_s && !retry.is_empty() && window.positions_m.len() > points.len() {
            let again: Vec<Detection> = retry.iter().map(|&i| detections[i].clone()).collect();
            let wide = observe_image(gpu, &ctx, &window.positions_m, &again, &options.association)?;
            for (&i, o) in retry.iter().zip(wide) {
                if o.raw.is_some() {
                    obs[i] = Observation { support_window_s: Some(support_s), ..o };
                }
            }
        }
        by_window[k] = Some((obs, points.is_empty()));
        Ok(())
    };
    run.sync = for_each_synchronised_scan(project, &times, sync_s.max(support_s), DEFAULT_CHUNK_POINTS, visit)?;
    run.scan_points_read = run.sync.points_in_windows;
    let mut by_image: Vec<(usize, Vec<Observation>)> = Vec::new();
    for (k, window) in by_window.into_iter().enumerate() {
        let (obs, no_scan) = window.ok_or_else(|| Error::InvalidInput(format!("window {k} was not read")))?;
        if no_scan {
            let image = &catalog.images[order[k]];
            run.warnings
                .images_without_scan
                .push(format!("{}/{}", catalog.cameras[image.camera_index].name, image.image));
        }
        by_image.push((order[k], obs));
    }
    by_image.sort_by_key(|(index, _)| *index);
    run.observations = by_image.into_iter().flat_map(|(_, o)| o).collect();
    Ok(run)
}
