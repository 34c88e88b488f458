//! Backprojection queries: every image that sees a 3D point, with its pixel, sorted by distance.

use glam::{DVec2, DVec3};
use serde::Serialize;

use super::depth_map::{build_depth_map, DepthTolerance};
use super::image_catalog::ImageCatalog;
use crate::camera::{Camera, ImagePoint, RejectReason};
use crate::geometry::Pose;
use crate::project::Project;
use crate::trajectory::Trajectory;
use crate::{Error, Result};

/// Backprojection settings.
#[derive(Debug, Clone, Copy)]
pub struct BackprojectOptions<'a> {
    /// Images whose centre is farther than this from the point are not considered, metres.
    pub max_range_m: f64,
    /// LiDAR points (mapping frame) whose depth map may hide the point; None = no occlusion test.
    pub occluders_in_world: Option<&'a [DVec3]>,
    /// Splat radius of the occlusion depth map, pixels.
    pub splat_radius_px: u32,
    /// How far behind the depth map the point may lie and still be visible.
    pub depth_tolerance: DepthTolerance,
}

impl Default for BackprojectOptions<'_> {
    fn default() -> Self {
        Self {
            max_range_m: 100.0,
            occluders_in_world: None,
            splat_radius_px: 2,
            depth_tolerance: DepthTolerance::default(),
        }
    }
}

/// Why an image within range does not show the point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ViewReject {
    /// The camera model rejected the projection.
    Projection(RejectReason),
    /// The point projects into the image but the LiDAR depth map has a nearer surface there.
    Occluded,
}

impl std::fmt::Display for ViewReject {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Projection(reason) => reason.fmt(f),
            Self::Occluded => f.write_str("occluded"),
        }
    }
}

/// An image that sees the point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ImageHit {
    /// Index into the catalogue's images.
    pub image_index: usize,
    /// Camera name.
    pub camera: String,
    /// Image file name.
    pub image: String,
    /// Capture time (camera clock), seconds.
    pub time_s: f64,
    /// Pixel, OpenCV convention (centre of the top-left pixel is (0, 0)).
    pub pixel: DVec2,
    /// Distance from the projection centre to the point, metres.
    pub distance_m: f64,
    /// Depth along the optical axis (range for equirectangular), metres.
    pub depth_m: f64,
}

/// An image within range that does not see the point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ImageMiss {
    /// Camera name.
    pub camera: String,
    /// Image file name.
    pub image: String,
    /// Distance from the projection centre to the point, metres.
    pub distance_m: f64,
    /// Why it does not see it.
    pub reason: ViewReject,
}

/// The answer to "which images see this point". No image seeing it is an empty `hits`, not an error.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BackprojectionResult {
    /// The queried point, mapping frame.
    pub point_in_world: DVec3,
    /// Images that see it, nearest first (ties by catalogue order).
    pub hits: Vec<ImageHit>,
    /// Images within range that do not see it, nearest first.
    pub misses: Vec<ImageMiss>,
    /// Images of the catalogue within `max_range_m` (hits + misses).
    pub candidate_images: usize,
    /// Images in the catalogue.
    pub total_images: usize,
}

/// Backproject one point: builds the project's image catalogue (for many points, build an
/// [`ImageCatalog`] once and call [`backproject_in`]).
pub fn backproject(
    project: &Project,
    trajectory: &Trajectory,
    point_in_world: DVec3,
    options: &BackprojectOptions,
) -> Result<BackprojectionResult> {
    let catalog = ImageCatalog::from_project(project, trajectory)?;
    backproject_in(&catalog, point_in_world, options)
}

/// Backproject one point into the images of `catalog` within range.
pub fn backproject_in(
    catalog: &ImageCatalog,
    point_in_world: DVec3,
    options: &BackprojectOptions,
) -> Result<BackprojectionResult> {
    if !point_in_world.is_finite() {
        return Err(Error::InvalidInput(format!("point {point_in_world} is not finite")));
    }
    if options.max_range_m.is_nan() || options.max_range_m <= 0.0 {
        return Err(Error::InvalidInput(format!("max_range_m must be positive, got {}", options.max_range_m)));
    }
    let candidates = catalog.within_range(point_in_world, options.max_range_m);
    let mut hits = Vec::new();
    let mut misses = Vec::new();
    for &index in &candidates {
        let image = &catalog.images[index];
        let cam = &catalog.cameras[image.camera_index];
        let distance_m = image.center_in_world.distance(point_in_world);
        let mut camera = cam.camera;
        camera.max_range_m = camera.max_range_m.min(options.max_range_m);
        let reason = match camera.project(image.camera_from_world.transform_point(point_in_world)) {
            Err(reason) => Some(ViewReject::Projection(reason)),
            Ok(seen) => match options.occluders_in_world {
                Some(occluders) if is_hidden(&camera, &image.camera_from_world, &seen, occluders, options)? => {
                    Some(ViewReject::Occluded)
                }
                _ => {
                    hits.push(ImageHit {
                        image_index: index,
                        camera: cam.name.clone(),
                        image: image.image.clone(),
                        time_s: image.camera_time_s,
                        pixel: seen.pixel,
                        distance_m,
                        depth_m: seen.depth_m,
                    });
                    None
                }
            },
        };
        if let Some(reason) = reason {
            misses.push(ImageMiss { camera: cam.name.clone(), image: image.image.clone(), distance_m, reason });
        }
    }
    // Stable sorts keep catalogue order among equal distances.
    hits.sort_by(|a, b| a.distance_m.total_cmp(&b.distance_m));
    misses.sort_by(|a, b| a.distance_m.total_cmp(&b.distance_m));
    Ok(BackprojectionResult {
        point_in_world,
        hits,
        misses,
        candidate_images: candidates.len(),
        total_images: catalog.images.len(),
    })
}

/// The occlusion test of one projected point: a depth map of the occluders (CPU twin; only those
/// nearer the camera than the point plus the tolerance can hide it) has a nearer surface at its pixel.
fn is_hidden(
    camera: &Camera,
    camera_from_world: &Pose,
    seen: &ImagePoint,
    occluders_in_world: &[DVec3],
    options: &BackprojectOptions,
) -> Result<bool> {
    let center = camera_from_world.inverse().translation;
    let reach_m = seen.range_m + options.depth_tolerance.at_m(seen.depth_m);
    let near: Vec<DVec3> =
        occluders_in_world.iter().copied().filter(|p| p.distance_squared(center) <= reach_m * reach_m).collect();
    if near.is_empty() {
        return Ok(false);
    }
    let map = build_depth_map(None, camera, camera_from_world, &near, options.splat_radius_px)?;
    Ok(!map.is_visible(seen.pixel.x, seen.pixel.y, seen.depth_m, &options.depth_tolerance))
}
