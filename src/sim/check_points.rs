//! The simulator's check-point file (`check_points.json` at the dataset root): the lane-dash
//! corners as surveyed points (exact) and, per point, its pixel in the nearest images that truly see
//! it (true calibration and trajectory, unoccluded) plus Gaussian measurement noise.

use std::path::Path;

use glam::{DVec2, DVec3};

use super::noise::gaussian;
use super::plane_grid::PlaneGrid;
use super::primitives::Ray;
use super::stretch::TimeWindow;
use super::world::World;
use crate::fusion::check_point_file::{CheckPointFile, MeasuredPixel, SurveyedPoint};
use crate::fusion::qc::lane_dash_corners;
use crate::geometry::Pose;
use crate::Result;

/// 1-sigma noise of the "measured" pixels, per axis, pixels.
pub const PIXEL_SIGMA_PX: f64 = 0.5;
/// Only images whose camera centre is within this of the point measure it, metres.
pub const MAX_RANGE_M: f64 = 25.0;
/// At most this many measurements per point (the nearest images).
pub const MAX_OBSERVATIONS: usize = 6;
/// A ray that hits a surface this much before the point is occluded, metres.
const OCCLUSION_SLACK_M: f64 = 0.05;
/// Noise seed offset (kept apart from the LiDAR, IMU and exposure streams).
const PIXEL_NOISE_SEED_XOR: u64 = 0xC4EC_7B01_0000_0017;

/// The check points of a corridor world whose `ground_truth/lanes.json` is written in `out_dir`,
/// measured in the images at `image_times_s[camera][k]` (named `{k:06}.png`) that `keep` holds.
/// Points no image sees are left out; points seen once are kept (QC reports them, not
/// intersected). Each corner looks only at the images whose camera centre is within
/// [`MAX_RANGE_M`] (a [`PlaneGrid`] of the centres), so the cost is linear in the corridor's length.
pub fn simulate_check_points(
    world: &World,
    seed: u64,
    out_dir: &Path,
    image_times_s: &[Vec<f64>],
    keep: TimeWindow,
) -> Result<CheckPointFile> {
    let corners = lane_dash_corners(&out_dir.join("ground_truth/lanes.json"))?;
    // Every kept image, camera by camera then in time order, with its true pose.
    let mut images: Vec<(usize, usize, Pose)> = Vec::new();
    for (ci, (cam, times)) in world.cameras.iter().zip(image_times_s).enumerate() {
        for (k, &t) in times.iter().enumerate().filter(|(_, &t)| keep.contains(t)) {
            images.push((ci, k, world.motion.world_from_body(t) * cam.mounting.body_from_sensor()));
        }
    }
    let grid = PlaneGrid::new(MAX_RANGE_M, images.iter().map(|(_, _, pose)| pose.translation.truncate()));
    let mut points = Vec::new();
    for (pk, corner) in corners.iter().enumerate() {
        let mut seen: Vec<(f64, MeasuredPixel)> = Vec::new();
        // Ascending candidate index is camera then time order, as a scan of every image.
        for i in grid.near(corner.point_in_world.truncate(), MAX_RANGE_M) {
            let (ci, k, world_from_camera) = &images[i];
            let cam = &world.cameras[*ci];
            let Some((distance_m, pixel)) = true_pixel(world, &cam.camera, world_from_camera, corner.point_in_world)
            else {
                continue;
            };
            let index = (pk * 100_000 + k) as u64;
            let noise = DVec2::new(
                gaussian(seed ^ PIXEL_NOISE_SEED_XOR, 2 * *ci as u64, index),
                gaussian(seed ^ PIXEL_NOISE_SEED_XOR, 2 * *ci as u64 + 1, index),
            ) * PIXEL_SIGMA_PX;
            let measured = pixel + noise;
            if cam.camera.contains_pixel(measured) {
                let m = MeasuredPixel {
                    camera: cam.name.clone(),
                    image: format!("{k:06}.png"),
                    pixel: measured,
                    line: None,
                };
                seen.push((distance_m, m));
            }
        }
        // Nearest first; stable, so ties keep camera then time order.
        seen.sort_by(|a, b| a.0.total_cmp(&b.0));
        seen.truncate(MAX_OBSERVATIONS);
        if !seen.is_empty() {
            points.push(SurveyedPoint {
                name: corner.name.clone(),
                point_in_world: corner.point_in_world,
                observations: seen.into_iter().map(|(_, m)| m).collect(),
            });
        }
    }
    Ok(CheckPointFile { path: out_dir.join("check_points.json"), points, has_observations: true })
}

/// The point's pixel and distance in a truly posed camera, when it is in range, in the image and
/// not hidden by a scene surface.
fn true_pixel(
    world: &World,
    camera: &crate::camera::Camera,
    world_from_camera: &crate::geometry::Pose,
    point: DVec3,
) -> Option<(f64, DVec2)> {
    let origin = world_from_camera.translation;
    let distance_m = origin.distance(point);
    if distance_m > MAX_RANGE_M {
        return None;
    }
    let seen = camera.project(world_from_camera.inverse().transform_point(point)).ok()?;
    let ray = Ray { origin, direction: (point - origin) / distance_m };
    let hidden = world.scene.cast(&ray, 1e-6, distance_m - OCCLUSION_SLACK_M).is_some();
    (!hidden).then_some((distance_m, seen.pixel))
}
