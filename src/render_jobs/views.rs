//! A job's views expanded into a fixed, named list (the order shards split): tiles, poses every N
//! metres, fly-through frames and image overlays, each with the region of points it draws.

use glam::{DVec2, DVec3};

use super::job_file::{RenderJob, ViewSpec};
use crate::fusion::image_catalog::ImageCatalog;
use crate::trajectory::Trajectory;
use crate::{Error, Result};

/// How one view looks at the scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ViewCamera {
    /// Orthographic from above, centred on `center_m`, `metres_per_px`.
    Top { center_m: DVec2, metres_per_px: f64 },
    /// Perspective from `eye_m` towards `target_m` (up +z, 60 deg vertical field of view), points
    /// within `range_m` of the eye.
    Perspective { eye_m: DVec3, target_m: DVec3, range_m: f64 },
    /// The LiDAR within `window_s` of image `image_index`'s time projected into it.
    Overlay { image_index: usize, window_s: f64 },
}

/// One view to render: its file name (unique in the job) and camera.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedView {
    pub name: String,
    pub size_px: [u32; 2],
    pub camera: ViewCamera,
}

impl PlannedView {
    /// Whether the point is in the region the view draws (overlays read their points by time).
    pub fn wants(&self, p: DVec3) -> bool {
        match self.camera {
            ViewCamera::Top { center_m, metres_per_px } => {
                let half = DVec2::new(f64::from(self.size_px[0]), f64::from(self.size_px[1])) * 0.5 * metres_per_px;
                let d = (p.truncate() - center_m).abs();
                d.x <= half.x && d.y <= half.y
            }
            ViewCamera::Perspective { eye_m, range_m, .. } => p.distance_squared(eye_m) <= range_m * range_m,
            ViewCamera::Overlay { .. } => false,
        }
    }
}

/// Position and unit driving direction (horizontal) at `time_s`.
fn pose_and_heading(trajectory: &Trajectory, time_s: f64) -> Result<(DVec3, DVec3)> {
    let (t0, t1) = trajectory.span_s().ok_or_else(|| Error::InvalidInput("empty trajectory".into()))?;
    let p = trajectory.world_from_body_at(time_s.clamp(t0, t1))?.translation;
    // Direction over half a second ahead (behind at the end).
    let (a, b) = if time_s + 0.5 <= t1 { (time_s, time_s + 0.5) } else { ((time_s - 0.5).max(t0), time_s) };
    let d = trajectory.world_from_body_at(b)?.translation - trajectory.world_from_body_at(a)?.translation;
    let flat = DVec3::new(d.x, d.y, 0.0);
    Ok((p, if flat.length() > 1e-6 { flat.normalize() } else { DVec3::X }))
}

/// Every view of `job`, in job order (views[0] first), each kind in its own fixed order.
pub fn plan_views(job: &RenderJob, trajectory: &Trajectory, catalog: &ImageCatalog) -> Result<Vec<PlannedView>> {
    let mut out = Vec::new();
    let poses = trajectory.poses();
    let times = trajectory.times_s();
    for (vi, spec) in job.views.iter().enumerate() {
        match spec {
            ViewSpec::TopTiles { tile_m, margin_m, size_px } => {
                let lo = poses.iter().fold(DVec2::INFINITY, |a, p| a.min(p.translation.truncate())) - *margin_m;
                let hi = poses.iter().fold(DVec2::NEG_INFINITY, |a, p| a.max(p.translation.truncate())) + *margin_m;
                let (cols, rows) =
                    (((hi.x - lo.x) / tile_m).ceil().max(1.0) as u32, ((hi.y - lo.y) / tile_m).ceil().max(1.0) as u32);
                let metres_per_px = tile_m / f64::from(size_px[0].min(size_px[1]));
                for r in 0..rows {
                    for c in 0..cols {
                        let center_m = lo + DVec2::new((f64::from(c) + 0.5) * tile_m, (f64::from(r) + 0.5) * tile_m);
                        out.push(PlannedView {
                            name: format!("v{vi}_top_r{r:03}_c{c:03}.png"),
                            size_px: *size_px,
                            camera: ViewCamera::Top { center_m, metres_per_px },
                        });
                    }
                }
            }
            ViewSpec::Perspective { every_m, height_m, range_m, size_px } => {
                let (mut travelled, mut next, mut k) = (0.0, 0.0, 0u32);
                for i in 0..poses.len() {
                    if i > 0 {
                        travelled += (poses[i].translation - poses[i - 1].translation).length();
                    }
                    if travelled + 1e-9 >= next {
                        let (p, dir) = pose_and_heading(trajectory, times[i])?;
                        let eye_m = p + DVec3::Z * *height_m;
                        out.push(PlannedView {
                            name: format!("v{vi}_perspective_{k:05}.png"),
                            size_px: *size_px,
                            camera: ViewCamera::Perspective { eye_m, target_m: p + dir * 20.0, range_m: *range_m },
                        });
                        k += 1;
                        next = f64::from(k) * every_m;
                    }
                }
            }
            ViewSpec::Flythrough { frames, behind_m, height_m, range_m, size_px } => {
                let (t0, t1) = trajectory.span_s().ok_or_else(|| Error::InvalidInput("empty trajectory".into()))?;
                for k in 0..*frames {
                    let t = t0 + (f64::from(k) + 0.5) / f64::from(*frames) * (t1 - t0);
                    let (p, dir) = pose_and_heading(trajectory, t)?;
                    out.push(PlannedView {
                        name: format!("v{vi}_flythrough_{k:05}.png"),
                        size_px: *size_px,
                        camera: ViewCamera::Perspective {
                            eye_m: p - dir * *behind_m + DVec3::Z * *height_m,
                            target_m: p + dir * 10.0,
                            range_m: *range_m,
                        },
                    });
                }
            }
            ViewSpec::ImageOverlay { images, window_s } => {
                for id in images {
                    let (camera, image) = id.split_once('/').ok_or_else(|| {
                        Error::InvalidInput(format!("views[{vi}]: image '{id}': expected CAMERA/IMAGE"))
                    })?;
                    let image_index = catalog.find(camera, image).ok_or_else(|| {
                        Error::InvalidInput(format!(
                            "views[{vi}]: image '{id}' is not in the project (or outside the trajectory)"
                        ))
                    })?;
                    let stem = image.rsplit_once('.').map_or(image, |(s, _)| s).replace(['/', '.'], "_");
                    let cam = &catalog.cameras[catalog.images[image_index].camera_index].camera;
                    out.push(PlannedView {
                        name: format!("v{vi}_overlay_{camera}_{stem}.png"),
                        size_px: [cam.width_px, cam.height_px],
                        camera: ViewCamera::Overlay { image_index, window_s: *window_s },
                    });
                }
            }
        }
    }
    Ok(out)
}
