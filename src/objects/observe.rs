//! Per image: project its synchronised scan (GPU kernel or CPU twin), associate each detection,
//! express the result in the LiDAR, camera and world frames.

use glam::DVec3;
use serde::Serialize;

use super::associate::{associate_indexed, AssociationOptions};
use super::classes::builtin_class;
use super::detections::Detection;
use super::pixel_index::PixelIndex;
use crate::camera::Camera;
use crate::fusion::projection::project_world_points;
use crate::geometry::Pose;
use crate::gpu::GpuContext;
use crate::kernels::project_points::ProjectPointsPipeline;
use crate::Result;

/// A position in the three frames.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Frames {
    pub lidar: DVec3,
    pub camera: DVec3,
    pub world: DVec3,
}

/// One detection and what the LiDAR said about it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Observation {
    /// Camera name.
    pub camera: String,
    /// Image file name.
    pub image: String,
    /// Frame id (the image's file stem).
    pub frame: String,
    /// Image time, trajectory clock, seconds.
    pub time_s: f64,
    pub class: String,
    pub confidence: f64,
    /// `[x1, y1, x2, y2]` after clipping to the image, pixel-edge coordinates.
    #[serde(rename = "box")]
    pub box_px: [f64; 4],
    /// Points of the synchronised scan that projected into the image.
    pub scan_points: usize,
    pub points_in_region: usize,
    pub points_kept: usize,
    /// Median depth of the region's points, metres (None without support).
    pub depth_m: Option<f64>,
    /// The visible-surface median (the rule's position), None = no LiDAR support.
    pub raw: Option<Frames>,
    /// After the class-size correction (equal to `raw` when it is off).
    pub corrected: Option<Frames>,
    /// Why there is no position (None when there is one).
    pub no_support: Option<String>,
    /// Half width of the scan window whose points placed it, seconds: the synchronised scan's,
    /// or the wider support window's when the synchronised scan alone had too few points (None
    /// without support).
    pub support_window_s: Option<f64>,
}

/// The image a set of detections belongs to, with its poses.
#[derive(Debug, Clone)]
pub struct ImageContext<'a> {
    pub camera_name: &'a str,
    pub image: &'a str,
    pub time_s: f64,
    pub camera: &'a Camera,
    pub camera_from_world: Pose,
    pub lidar_from_world: Pose,
}

fn frame_id(image: &str) -> String {
    std::path::Path::new(image).file_stem().and_then(|s| s.to_str()).unwrap_or(image).to_string()
}

/// Project `points_in_world` into the image once and associate every detection.
pub fn observe_image(
    gpu: Option<(&GpuContext, &ProjectPointsPipeline)>,
    ctx: &ImageContext<'_>,
    points_in_world: &[DVec3],
    detections: &[Detection],
    options: &AssociationOptions,
) -> Result<Vec<Observation>> {
    let projected = project_world_points(gpu, ctx.camera, &ctx.camera_from_world, points_in_world)?;
    let scan_points = projected.iter().filter(|p| p.code == 0).count();
    let index = PixelIndex::new(&projected);
    let world_from_camera = ctx.camera_from_world.inverse();
    let frames = |camera: DVec3| {
        let world = world_from_camera.transform_point(camera);
        Frames { lidar: ctx.lidar_from_world.transform_point(world), camera, world }
    };
    Ok(detections
        .iter()
        .map(|d| {
            let base = base_observation(ctx, d, scan_points);
            let class = builtin_class(&d.class);
            match associate_indexed(d, class, &index, &projected, points_in_world, &ctx.camera_from_world, options) {
                Ok(a) => Observation {
                    points_in_region: a.points_in_region,
                    points_kept: a.points_kept,
                    depth_m: Some(a.depth_m),
                    raw: Some(frames(a.position_in_camera)),
                    corrected: Some(frames(a.corrected_in_camera)),
                    ..base
                },
                Err(n) => Observation {
                    points_in_region: n.points_in_region,
                    points_kept: n.points_kept,
                    no_support: Some(n.reason),
                    ..base
                },
            }
        })
        .collect())
}

/// The observation of `d` before association: no support yet, no reason.
fn base_observation(ctx: &ImageContext<'_>, d: &Detection, scan_points: usize) -> Observation {
    Observation {
        camera: ctx.camera_name.to_string(),
        image: ctx.image.to_string(),
        frame: frame_id(ctx.image),
        time_s: ctx.time_s,
        class: builtin_class(&d.class).map_or(d.class.clone(), |c| c.name().to_string()),
        confidence: d.confidence,
        box_px: d.box_px,
        scan_points,
        points_in_region: 0,
        points_kept: 0,
        depth_m: None,
        raw: None,
        corrected: None,
        no_support: None,
        support_window_s: None,
    }
}

/// Every detection of an image without a scan: "no LiDAR support", with the reason.
pub fn unsupported(ctx: &ImageContext<'_>, detections: &[Detection], reason: &str) -> Vec<Observation> {
    detections
        .iter()
        .map(|d| Observation { no_support: Some(reason.to_string()), ..base_observation(ctx, d, 0) })
        .collect()
}
