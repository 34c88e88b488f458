//! One detection + the synchronised scan projected into its image -> a 3D position: points in the
//! box's region, median depth d, keep points within tau = max(tau_min, tau_rel * d) of it, position =
//! coordinate-wise median (camera frame); optionally moved back along the viewing ray by the class's
//! typical half depth.

use glam::DVec3;
use serde::Serialize;

use super::classes::{region_fractions, ClassSpec};
use super::detections::Detection;
use super::pixel_index::PixelIndex;
use crate::camera::RejectReason;
use crate::geometry::Pose;
use crate::kernels::project_points::ProjectedPoint;

/// Association settings (defaults: the rule of the design, central half of the box).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AssociationOptions {
    /// Width and height of the centred box region read, as a fraction of the box (0 < f <= 1);
    /// classes with their own region (trees) ignore it.
    pub central_fraction: f64,
    /// Lower bound of the depth tolerance tau, metres.
    pub tau_min_m: f64,
    /// tau relative to the median depth.
    pub tau_relative: f64,
    /// Fewer kept points than this is "no LiDAR support".
    pub min_points: usize,
    /// Apply the class-size correction (move back along the ray by the class's half depth).
    pub size_correction: bool,
}

impl Default for AssociationOptions {
    fn default() -> Self {
        Self { central_fraction: 0.5, tau_min_m: 0.5, tau_relative: 0.1, min_points: 3, size_correction: true }
    }
}

/// A detection's 3D position from its LiDAR support.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Association {
    /// Projected points inside the box region.
    pub points_in_region: usize,
    /// Of those, points within tau of the median depth (the position's support).
    pub points_kept: usize,
    /// Median depth (camera z) of the region's points, metres.
    pub depth_m: f64,
    /// The depth tolerance used, metres.
    pub tau_m: f64,
    /// Coordinate-wise median of the kept points, camera frame (x right, y down, z forward).
    pub position_in_camera: DVec3,
    /// `position_in_camera` moved back along its viewing ray by the class's half depth (equal to it
    /// when the correction is off or the class has no size).
    pub corrected_in_camera: DVec3,
}

/// Why a detection got no position ("no LiDAR support": reported, not an error).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NoSupport {
    pub points_in_region: usize,
    pub points_kept: usize,
    pub reason: String,
}

/// The median of `values` (mean of the middle two for an even count); None when empty.
pub fn median(values: &mut [f64]) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    values.sort_by(f64::total_cmp);
    let n = values.len();
    Some(if n % 2 == 1 { values[n / 2] } else { 0.5 * (values[n / 2 - 1] + values[n / 2]) })
}

/// The box region in the projection's pixel convention (pixel centres at integers, so a box edge
/// e is at e - 0.5): `[u0, u1, v0, v1]`, a point is inside when `u0 <= u < u1`, `v0 <= v < v1`.
pub fn region_px(box_px: [f64; 4], fractions: [f64; 4]) -> [f64; 4] {
    let [x1, y1, x2, y2] = box_px;
    let (w, h) = (x2 - x1, y2 - y1);
    [x1 + fractions[0] * w - 0.5, x1 + fractions[1] * w - 0.5, y1 + fractions[2] * h - 0.5, y1 + fractions[3] * h - 0.5]
}

/// Associate `detection` with the points of its image. `projected[i]` is the kernel's (or twin's)
/// projection of `points_in_world[i]` through `camera_from_world`; selection uses the projected
/// pixel and depth, the position is computed in f64 from the original points. Bins the points for
/// this one box; for many boxes of one image build a [`PixelIndex`] once and use
/// [`associate_indexed`].
pub fn associate(
    detection: &Detection,
    class: Option<&ClassSpec>,
    projected: &[ProjectedPoint],
    points_in_world: &[DVec3],
    camera_from_world: &Pose,
    options: &AssociationOptions,
) -> Result<Association, NoSupport> {
    let index = PixelIndex::new(projected);
    associate_indexed(detection, class, &index, projected, points_in_world, camera_from_world, options)
}

/// [`associate`] with the image's points already binned (`index` built from `projected`): the box
/// visits only the cells it overlaps; the same answer as scanning every point.
pub fn associate_indexed(
    detection: &Detection,
    class: Option<&ClassSpec>,
    index: &PixelIndex,
    projected: &[ProjectedPoint],
    points_in_world: &[DVec3],
    camera_from_world: &Pose,
    options: &AssociationOptions,
) -> Result<Association, NoSupport> {
    let region = region_px(detection.box_px, region_fractions(class, options.central_fraction));
    associate_selected(
        class,
        &index.points_in(projected, region),
        projected,
        points_in_world,
        camera_from_world,
        options,
    )
}

/// The rule on the points already selected for a box (`inside`: indices of the valid projected
/// points in its region): median depth, tau, coordinate-wise median, the size correction.
pub fn associate_selected(
    class: Option<&ClassSpec>,
    inside: &[usize],
    projected: &[ProjectedPoint],
    points_in_world: &[DVec3],
    camera_from_world: &Pose,
    options: &AssociationOptions,
) -> Result<Association, NoSupport> {
    let no_support =
        |kept: usize, reason: String| NoSupport { points_in_region: inside.len(), points_kept: kept, reason };
    let mut depths: Vec<f64> = inside.iter().map(|&i| f64::from(projected[i].depth_m)).collect();
    let Some(depth_m) = median(&mut depths) else {
        return Err(no_support(0, "no LiDAR point projects into the box region".into()));
    };
    let tau_m = options.tau_min_m.max(options.tau_relative * depth_m);
    let kept: Vec<DVec3> = inside
        .iter()
        .filter(|&&i| (f64::from(projected[i].depth_m) - depth_m).abs() <= tau_m)
        .map(|&i| camera_from_world.transform_point(points_in_world[i]))
        .collect();
    if kept.len() < options.min_points.max(1) {
        return Err(no_support(
            kept.len(),
            format!(
                "{} points within tau = {tau_m:.2} m of the median depth (at least {} needed)",
                kept.len(),
                options.min_points
            ),
        ));
    }
    let axis = |f: fn(&DVec3) -> f64| {
        let mut v: Vec<f64> = kept.iter().map(f).collect();
        median(&mut v).unwrap_or(f64::NAN)
    };
    let position_in_camera = DVec3::new(axis(|p| p.x), axis(|p| p.y), axis(|p| p.z));
    let half_depth_m = match (options.size_correction, class) {
        (true, Some(spec)) => spec.half_depth_m,
        _ => 0.0,
    };
    let corrected_in_camera = position_in_camera + position_in_camera.normalize_or_zero() * half_depth_m;
    Ok(Association {
        points_in_region: inside.len(),
        points_kept: kept.len(),
        depth_m,
        tau_m,
        position_in_camera,
        corrected_in_camera,
    })
}

/// Reject counts of a projection, for summaries (how many points each reason removed).
pub fn reject_counts(projected: &[ProjectedPoint]) -> Vec<(&'static str, u64)> {
    RejectReason::ALL
        .iter()
        .map(|r| (r.as_str(), projected.iter().filter(|p| p.code == r.code()).count() as u64))
        .filter(|(_, n)| *n > 0)
        .collect()
}
