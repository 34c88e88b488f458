//! Views rendered with a plan's tiles (`georay plan --views JOB.toml`): the render job's views
//! (expanded exactly as `georay render` expands them) each go to the tile owning the trajectory
//! station nearest the view's anchor, and run-shard renders a tile's views with the batch
//! renderer's own drawing path, so a view's PNG is the bytes `georay render JOB.toml` writes.

use std::path::{Path, PathBuf};

use georay_render::PointCloudRenderer;
use glam::DVec2;
use serde::{Deserialize, Serialize};

use super::fingerprint::file_sha256;
use super::plan_file::{LoadedPlan, PlanViews, Tile};
use crate::fusion::image_catalog::ImageCatalog;
use crate::fusion::sensors::project_trajectory;
use crate::gpu::GpuContext;
use crate::project::Project;
use crate::render_jobs::views::{plan_views, PlannedView, ViewCamera};
use crate::render_jobs::{render_views, RenderJob};
use crate::trajectory::Trajectory;
use crate::{Error, Result};

/// Trajectory samples for the nearest-station search are taken at most this far apart, metres.
const ANCHOR_STEP_M: f64 = 1.0;

/// One rendered view as a done marker records it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ViewDone {
    pub name: String,
    pub bytes: u64,
    pub sha256: String,
}

/// Read the job, check it draws the plan's project, and expand its views.
fn expand(job_path: &Path, project_path: &Path) -> Result<(RenderJob, Project, ImageCatalog, Vec<PlannedView>)> {
    let job = RenderJob::read(job_path)?;
    let canonical = |p: &Path| std::fs::canonicalize(p).map_err(|e| Error::io(p, e));
    if canonical(&job.project)? != canonical(project_path)? {
        return Err(Error::Config {
            path: job_path.to_path_buf(),
            message: format!(
                "the render job draws {}, the plan colorizes {}: a plan's views must draw its own project",
                job.project.display(),
                project_path.display()
            ),
        });
    }
    let project = Project::load(&job.project)?;
    let trajectory = project_trajectory(&project)?;
    // The catalogue `georay render` builds, so overlay views resolve to the same images.
    let catalog = ImageCatalog::from_project(&project, &trajectory)?;
    let views = plan_views(&job, &trajectory, &catalog)?;
    Ok((job, project, catalog, views))
}

/// Assign the views of `job_path` to `tiles` (filling each tile's `views`, in job order); returns
/// what the plan records.
pub fn assign_views(job_path: &Path, project_path: &Path, tiles: &mut [Tile]) -> Result<PlanViews> {
    let (sha256, _) = file_sha256(job_path)?;
    let (_, project, catalog, views) = expand(job_path, project_path)?;
    let trajectory = project_trajectory(&project)?;
    let samples = anchor_samples(&trajectory);
    if tiles.is_empty() || samples.is_empty() {
        return Err(Error::Degenerate("no tiles or no trajectory to hang the views on".into()));
    }
    for view in &views {
        let time_s = match view.camera {
            ViewCamera::Overlay { image_index, .. } => catalog.images[image_index].trajectory_time_s,
            ViewCamera::Top { center_m, .. } => nearest_time(&samples, center_m),
            ViewCamera::Perspective { eye_m, .. } => nearest_time(&samples, eye_m.truncate()),
        };
        // The tile owning that time: the last whose owned span starts at or before it.
        let k = tiles.partition_point(|t| t.time_s[0] <= time_s).saturating_sub(1);
        tiles[k].views.push(view.name.clone());
    }
    Ok(PlanViews {
        job: std::fs::canonicalize(job_path).map_err(|e| Error::io(job_path, e))?,
        sha256,
        count: views.len(),
    })
}

/// Trajectory positions (horizontal) and times, one every [`ANCHOR_STEP_M`] of driving.
fn anchor_samples(trajectory: &Trajectory) -> Vec<(DVec2, f64)> {
    let mut out: Vec<(DVec2, f64)> = Vec::new();
    for (pose, &t) in trajectory.poses().iter().zip(trajectory.times_s()) {
        let p = pose.translation.truncate();
        if out.last().is_none_or(|(q, _)| q.distance(p) >= ANCHOR_STEP_M) {
            out.push((p, t));
        }
    }
    out
}

/// Time of the sample nearest `p` (the first of equals).
fn nearest_time(samples: &[(DVec2, f64)], p: DVec2) -> f64 {
    samples
        .iter()
        .fold((f64::INFINITY, samples[0].1), |best, (q, t)| {
            let d = q.distance_squared(p);
            if d < best.0 {
                (d, *t)
            } else {
                best
            }
        })
        .1
}

/// A task's view renderer: the job expanded once, the renderer made once.
pub struct TileViewRenderer<'a> {
    ctx: &'a GpuContext,
    renderer: PointCloudRenderer,
    catalog: ImageCatalog,
    files: Vec<PathBuf>,
    views: Vec<PlannedView>,
}

impl<'a> TileViewRenderer<'a> {
    /// For `plan`'s views on `ctx`; errors when the job file changed since planning.
    pub fn new(plan: &LoadedPlan, spec: &PlanViews, ctx: &'a GpuContext) -> Result<Self> {
        let (sha, len) = file_sha256(&spec.job)?;
        if sha != spec.sha256 {
            return Err(Error::InvalidInput(format!(
                "{} (render job, {len} bytes) changed since {} was planned: sha256 {sha}, planned {}. Plan again (georay plan)",
                spec.job.display(),
                plan.path.display(),
                spec.sha256
            )));
        }
        let (job, _, catalog, views) = expand(&spec.job, &plan.plan.project)?;
        if views.len() != spec.count {
            return Err(Error::InvalidInput(format!(
                "{}: {} views now, {} when {} was planned. Plan again (georay plan)",
                spec.job.display(),
                views.len(),
                spec.count,
                plan.path.display()
            )));
        }
        let files = Project::load(&job.project)?.lidars.iter().flat_map(|l| l.paths.iter().cloned()).collect();
        Ok(Self { ctx, renderer: PointCloudRenderer::new(&ctx.device), catalog, files, views })
    }

    /// Render `tile`'s views into `out` (each PNG atomic) and describe them for its marker.
    pub fn render(&self, tile: &Tile, out: &Path) -> Result<Vec<ViewDone>> {
        let todo = tile
            .views
            .iter()
            .map(|name| {
                self.views.iter().find(|v| &v.name == name).ok_or_else(|| {
                    Error::InvalidInput(format!("tile {}: view {name} is not in the render job", tile.id))
                })
            })
            .collect::<Result<Vec<_>>>()?;
        std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
        let (_, written) =
            render_views(self.ctx, &self.renderer, &self.catalog, &self.files, &todo, out, &mut |_, _| {})?;
        written.iter().zip(&tile.views).map(|(path, name)| view_done(path, name)).collect()
    }
}

fn view_done(path: &Path, name: &str) -> Result<ViewDone> {
    let (sha256, bytes) = file_sha256(path)?;
    Ok(ViewDone { name: name.to_string(), bytes, sha256 })
}

/// Whether every recorded view is on disk in `dir` with its recorded size and SHA-256.
pub fn views_intact(dir: &Path, views: &[ViewDone]) -> bool {
    views.iter().all(|v| file_sha256(&dir.join(&v.name)).is_ok_and(|(sha, len)| sha == v.sha256 && len == v.bytes))
}
