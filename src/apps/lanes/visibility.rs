//! Which images see an ROI: its points projected through each nearby image's full camera model,
//! hidden where a depth map of the LiDAR occluders (cars, cones, poles) is nearer.

use glam::{DVec2, DVec3};
use serde::Serialize;

use super::rois::Roi;
use crate::fusion::depth_map::{build_depth_map, DepthTolerance};
use crate::fusion::image_catalog::ImageCatalog;
use crate::Result;

/// How images are searched for an ROI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewOptions {
    /// Images whose centre is within this distance of some ROI point are tried, metres.
    pub max_range_m: f64,
    /// Splat radius of the occluder depth map, pixels.
    pub splat_radius_px: u32,
    pub depth_tolerance: DepthTolerance,
}

impl Default for ViewOptions {
    fn default() -> Self {
        Self { max_range_m: 40.0, splat_radius_px: 2, depth_tolerance: DepthTolerance::default() }
    }
}

/// An image that sees (part of) an ROI.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RoiView {
    pub image_index: usize,
    pub camera: String,
    pub image: String,
    pub time_s: f64,
    /// Distance from the camera centre to the nearest ROI point, metres.
    pub distance_m: f64,
    /// ROI points (pairs, left then right) visible, and in all.
    pub visible_points: usize,
    pub total_points: usize,
    /// Per ROI point (pairs, left then right): its pixel when it projects and is not hidden.
    #[serde(skip)]
    pub pixels: Vec<Option<DVec2>>,
}

/// Images of `catalog` that see at least one point of `roi`, by camera then time. `occluders` are
/// LiDAR points (mapping frame) that may hide the road: anything standing on it.
pub fn images_seeing(
    catalog: &ImageCatalog,
    roi: &Roi,
    occluders: &[DVec3],
    options: &ViewOptions,
) -> Result<Vec<RoiView>> {
    let points: Vec<DVec3> = roi.points().map(DVec3::from_array).collect();
    let mut candidates: Vec<usize> = Vec::new();
    // Candidates near any point, sampled every few metres of the ROI.
    let step = (points.len() / 2 / 15).max(1) * 2;
    for p in points.iter().step_by(step).chain(points.last()) {
        candidates.extend(catalog.within_range(*p, options.max_range_m));
    }
    candidates.sort_unstable();
    candidates.dedup();
    let mut views = Vec::new();
    for index in candidates {
        let image = &catalog.images[index];
        let cam = &catalog.cameras[image.camera_index];
        let centre = image.center_in_world;
        let seen: Vec<(usize, DVec2, f64)> = points
            .iter()
            .enumerate()
            .filter_map(|(k, p)| {
                let ip = cam.camera.project(image.camera_from_world.transform_point(*p)).ok()?;
                Some((k, ip.pixel, ip.depth_m))
            })
            .collect();
        if seen.is_empty() {
            continue;
        }
        let reach = options.max_range_m + 10.0;
        let near: Vec<DVec3> =
            occluders.iter().copied().filter(|o| o.distance_squared(centre) <= reach * reach).collect();
        let map = if near.is_empty() {
            None
        } else {
            Some(build_depth_map(None, &cam.camera, &image.camera_from_world, &near, options.splat_radius_px)?)
        };
        let mut pixels = vec![None; points.len()];
        for (k, px, depth) in &seen {
            if map.as_ref().is_none_or(|m| m.is_visible(px.x, px.y, *depth, &options.depth_tolerance)) {
                pixels[*k] = Some(*px);
            }
        }
        let visible = pixels.iter().filter(|p| p.is_some()).count();
        if visible == 0 {
            continue;
        }
        let distance_m = points.iter().map(|p| p.distance(centre)).fold(f64::INFINITY, f64::min);
        views.push(RoiView {
            image_index: index,
            camera: cam.name.clone(),
            image: image.image.clone(),
            time_s: image.camera_time_s,
            distance_m,
            visible_points: visible,
            total_points: points.len(),
            pixels,
        });
    }
    views.sort_by(|a, b| {
        (a.camera.as_str(), a.time_s).partial_cmp(&(b.camera.as_str(), b.time_s)).unwrap_or(std::cmp::Ordering::Equal)
    });
    Ok(views)
}
