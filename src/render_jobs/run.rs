//! Run a render job's share of views on one device: views already on disk are skipped (resumable),
//! the rest rendered in batches, each batch one streaming pass over the LiDAR files, each PNG
//! written atomically. Shards split the fixed view list, so N runs write what one run writes.

use std::path::{Path, PathBuf};

use georay_render::{ColorMap, PointCloudRenderer, PointColors, PointScene, View};
use glam::{DVec3, Vec2};
use serde::Serialize;

use super::job_file::RenderJob;
use super::views::{plan_views, PlannedView, ViewCamera};
use crate::fusion::image_catalog::ImageCatalog;
use crate::fusion::projection::project_world_points;
use crate::fusion::sensors::project_trajectory;
use crate::gpu::GpuContext;
use crate::io::{open_point_cloud, read_positions_near_time};
use crate::project::shard_index::ShardIndex;
use crate::project::Project;
use crate::report::depth_overlay::draw_depth_dots;
use crate::report::draw::{load_image, render_error, save_png};
use crate::Result;

/// Views rendered per streaming pass at most.
pub const BATCH_VIEWS: usize = 8;
/// Points a batch may hold over its views' regions (a view alone may exceed it): with
/// [`BATCH_VIEWS`] this bounds memory whatever the corridor length (24 bytes a point: ~380 MB).
pub const MAX_BATCH_POINTS: u64 = 16_000_000;
/// Points read per chunk.
const CHUNK_POINTS: usize = 1 << 20;

/// What a run did.
#[derive(Debug, Clone, Serialize)]
pub struct RenderSummary {
    pub shard: ShardIndex,
    /// Views of the whole job.
    pub views_total: usize,
    /// Of those, this shard's.
    pub views_in_shard: usize,
    pub rendered: usize,
    /// This shard's views already on disk (not redrawn).
    pub skipped_existing: usize,
    /// Points drawn over all rendered views.
    pub points_drawn: u64,
    /// Files written, in view order.
    pub written: Vec<PathBuf>,
}

/// Render `shard`'s views of `job` into `out`; `progress(done, total)` after each view.
pub fn run_render_job(
    ctx: &GpuContext,
    job: &RenderJob,
    shard: ShardIndex,
    out: &Path,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<RenderSummary> {
    let project = Project::load(&job.project)?;
    let trajectory = project_trajectory(&project)?;
    let catalog = ImageCatalog::from_project(&project, &trajectory)?;
    let views = plan_views(job, &trajectory, &catalog)?;
    std::fs::create_dir_all(out).map_err(|e| crate::Error::io(out, e))?;
    let mine: Vec<&PlannedView> = views.iter().enumerate().filter(|(k, _)| shard.owns(*k)).map(|(_, v)| v).collect();
    let todo: Vec<&PlannedView> = mine.iter().copied().filter(|v| !out.join(&v.name).is_file()).collect();
    let files: Vec<PathBuf> = project.lidars.iter().flat_map(|l| l.paths.iter().cloned()).collect();
    let renderer = PointCloudRenderer::new(&ctx.device);
    let mut summary = RenderSummary {
        shard,
        views_total: views.len(),
        views_in_shard: mine.len(),
        rendered: 0,
        skipped_existing: mine.len() - todo.len(),
        points_drawn: 0,
        written: Vec::new(),
    };
    let (points_drawn, written) = render_views(ctx, &renderer, &catalog, &files, &todo, out, progress)?;
    summary.rendered = written.len();
    summary.points_drawn = points_drawn;
    summary.written = written;
    Ok(summary)
}

/// Render `todo` (in order) into `out` from the points of `files`, batch by batch (one streaming
/// pass each), every PNG written atomically; `progress(done, total)` after each view. Returns the
/// points drawn and the files written. The one drawing path of `georay render` and of run-shard's
/// tile views, so both write the same bytes for a view.
pub fn render_views(
    ctx: &GpuContext,
    renderer: &PointCloudRenderer,
    catalog: &ImageCatalog,
    files: &[PathBuf],
    todo: &[&PlannedView],
    out: &Path,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<(u64, Vec<PathBuf>)> {
    let (mut points_drawn, mut written) = (0u64, Vec::new());
    for batch in batches(todo, files)? {
        let batch = batch.as_slice();
        let mut regions: Vec<Vec<DVec3>> = vec![Vec::new(); batch.len()];
        if batch.iter().any(|v| !matches!(v.camera, ViewCamera::Overlay { .. })) {
            for f in files {
                let mut reader = open_point_cloud(f)?;
                while let Some(chunk) = reader.next_chunk(CHUNK_POINTS)? {
                    for &p in &chunk.positions_m {
                        for (region, view) in regions.iter_mut().zip(batch) {
                            if view.wants(p) {
                                region.push(p);
                            }
                        }
                    }
                }
            }
        }
        for (view, points) in batch.iter().zip(regions) {
            let path = out.join(&view.name);
            let drawn = match view.camera {
                ViewCamera::Overlay { image_index, window_s } => {
                    let image = &catalog.images[image_index];
                    let camera = &catalog.cameras[image.camera_index];
                    let near = read_positions_near_time(files, image.trajectory_time_s, window_s)?;
                    let projected = project_world_points(None, &camera.camera, &image.camera_from_world, &near)?;
                    let mut picture = load_image(&camera.images_dir.join(&image.image), 1.0)?;
                    let n = draw_depth_dots(&mut picture, &projected, 2.0, 50.0, 2);
                    save_png(&path, &picture)?;
                    n as u64
                }
                camera => {
                    let image = render_points(ctx, renderer, view, camera, &points)?;
                    save_png(&path, &image)?;
                    points.len() as u64
                }
            };
            points_drawn += drawn;
            written.push(path);
            progress(written.len(), todo.len());
        }
    }
    Ok((points_drawn, written))
}

/// `views` grouped in order into batches of at most [`BATCH_VIEWS`] views and
/// [`MAX_BATCH_POINTS`] region points (counted in one streaming pass; a single view may exceed it).
fn batches<'a>(views: &[&'a PlannedView], files: &[PathBuf]) -> Result<Vec<Vec<&'a PlannedView>>> {
    let mut counts = vec![0u64; views.len()];
    if views.iter().any(|v| !matches!(v.camera, ViewCamera::Overlay { .. })) {
        for f in files {
            let mut reader = open_point_cloud(f)?;
            while let Some(chunk) = reader.next_chunk(CHUNK_POINTS)? {
                for &p in &chunk.positions_m {
                    for (n, view) in counts.iter_mut().zip(views) {
                        *n += u64::from(view.wants(p));
                    }
                }
            }
        }
    }
    let (mut out, mut current, mut held): (Vec<Vec<&PlannedView>>, Vec<&PlannedView>, u64) =
        (Vec::new(), Vec::new(), 0);
    for (&view, &n) in views.iter().zip(&counts) {
        if !current.is_empty() && (current.len() == BATCH_VIEWS || held + n > MAX_BATCH_POINTS) {
            out.push(std::mem::take(&mut current));
            held = 0;
        }
        current.push(view);
        held += n;
    }
    if !current.is_empty() {
        out.push(current);
    }
    Ok(out)
}

/// The view's points drawn relative to its own origin (f32 stays exact near it), coloured by
/// height between the 2nd and 98th percentile of its points.
fn render_points(
    ctx: &GpuContext,
    renderer: &PointCloudRenderer,
    view: &PlannedView,
    camera: ViewCamera,
    points: &[DVec3],
) -> Result<georay_render::RgbaImage> {
    let [w, h] = view.size_px;
    let (origin, mut v) = match camera {
        ViewCamera::Top { center_m, metres_per_px } => {
            let (z0, z1) = points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, p| (a.0.min(p.z), a.1.max(p.z)));
            let (z0, z1) = if z0.is_finite() { (z0, z1) } else { (0.0, 1.0) };
            let origin = center_m.extend(0.0);
            (origin, View::top_orthographic(w, h, Vec2::ZERO, metres_per_px as f32, z0 as f32, z1 as f32))
        }
        ViewCamera::Perspective { eye_m, target_m, .. } => {
            let v =
                View::look_at(w, h, glam::Vec3::ZERO, (target_m - eye_m).as_vec3(), glam::Vec3::Z, 60f32.to_radians());
            (eye_m, v)
        }
        ViewCamera::Overlay { .. } => {
            return Err(crate::Error::InvalidInput("overlay views are not point renders".into()))
        }
    };
    v.point_size_px = 2.0;
    v.background = [18, 20, 26, 255];
    let positions: Vec<[f32; 3]> = points.iter().map(|&p| (p - origin).as_vec3().to_array()).collect();
    let values: Vec<f32> = points.iter().map(|p| p.z as f32).collect();
    let mut sorted = values.clone();
    sorted.sort_by(f32::total_cmp);
    let pick = |q: f64| sorted.get(((sorted.len().saturating_sub(1)) as f64 * q) as usize).copied().unwrap_or(0.0);
    let (lo, hi) = (pick(0.02), pick(0.98).max(pick(0.02) + 0.01));
    let colors = PointColors::Scalar { values: &values, map: ColorMap::Turbo, min: lo, max: hi };
    renderer.render(&ctx.device, &ctx.queue, &PointScene { positions: &positions, colors }, &v).map_err(render_error)
}
