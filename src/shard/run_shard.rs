//! `georay run-shard`: colorize one task's tiles into `<plan stem>.tiles/`. Per tile: its owned
//! points plus context read from the input (seeking with the LAZ chunk table), coloured by the
//! colorize engine, written atomically as `tile_NNNNN.laz`, then a done marker carrying the plan's
//! SHA-256 and the output's. A tile whose marker matches is skipped, so reruns resume and a task
//! killed midway and run again gives the same bytes. A plan made with views (`georay plan --views`)
//! renders each tile's views too (into `<plan stem>.tiles/views/`, recorded in its marker).

use std::path::PathBuf;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::fingerprint::file_sha256;
use super::plan_file::{LoadedPlan, Tile};
use super::tile_views::{views_intact, TileViewRenderer, ViewDone};
use crate::fusion::colorize::{colorize_stream, colorize_write_options, StreamChunk};
use crate::fusion::image_catalog::ImageCatalog;
use crate::fusion::sensors::project_trajectory;
use crate::gpu::{GpuContext, ResolvedBackend};
use crate::io::{write_bytes_atomically, LasReader, LasWriter, PointChunk};
use crate::project::Project;
use crate::{Error, Result};

/// A tile's done marker (`tile_NNNNN.done.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TileDone {
    pub tile: u32,
    /// SHA-256 of the plan file the tile was made for.
    pub plan_sha256: String,
    pub output: PathBuf,
    pub output_bytes: u64,
    pub output_sha256: String,
    pub points: u64,
    pub points_colored: u64,
    pub points_read: u64,
    pub images_used: u64,
    pub backend: String,
    pub elapsed_s: f64,
    /// Peak resident memory of the task process when the tile finished (VmHWM), MiB.
    pub peak_rss_mib: f64,
    /// The tile's rendered views (in `<plan stem>.tiles/views/`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub views: Vec<ViewDone>,
}

/// What a run did.
#[derive(Debug, Clone, Serialize)]
pub struct ShardSummary {
    pub task: u32,
    pub tasks: u32,
    pub tiles: Vec<u32>,
    pub colorized: Vec<u32>,
    /// Tiles whose valid marker was already there (not redone).
    pub skipped_done: Vec<u32>,
    pub elapsed_s: f64,
}

/// The marker of tile `id` when it is valid for this plan: it parses, names the plan's SHA-256,
/// and the output exists with the recorded size and SHA-256.
pub fn valid_marker(plan: &LoadedPlan, id: u32) -> Option<TileDone> {
    let text = std::fs::read(plan.tile_marker(id)).ok()?;
    let done: TileDone = serde_json::from_slice(&text).ok()?;
    let out = plan.tile_output(id);
    let views_wanted = plan.plan.tiles.get(id as usize).map_or(0, |t| t.views.len());
    let ok = done.tile == id
        && done.plan_sha256 == plan.sha256
        && {
            let (sha, len) = file_sha256(&out).ok()?;
            sha == done.output_sha256 && len == done.output_bytes
        }
        && done.views.len() == views_wanted
        && views_intact(&plan.views_dir(), &done.views);
    ok.then_some(done)
}

/// Peak resident set of this process (VmHWM from /proc), MiB; 0 where unknown.
pub fn peak_rss_mib() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let kib = status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok());
    kib.unwrap_or(0.0) / 1024.0
}

/// Run task `task` of `plan` (its tiles in order); `progress(tiles_done, tiles)` after each. A
/// plan with views needs [`run_shard_with_views`].
pub fn run_shard(
    plan: &LoadedPlan,
    task: u32,
    backend: ResolvedBackend,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<ShardSummary> {
    run_shard_with_views(plan, task, backend, None, progress)
}

/// [`run_shard`], rendering the tiles' views (when the plan has them) on `gpu`.
pub fn run_shard_with_views(
    plan: &LoadedPlan,
    task: u32,
    backend: ResolvedBackend,
    gpu: Option<&GpuContext>,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<ShardSummary> {
    let started = Instant::now();
    let tasks = plan.plan.tasks.len() as u32;
    let ids = plan.plan.tasks.get(task as usize).cloned().ok_or_else(|| {
        Error::InvalidInput(format!(
            "task {task} is out of range: {} has {tasks} tasks (0..={})",
            plan.path.display(),
            tasks.saturating_sub(1)
        ))
    })?;
    let project = Project::load(&plan.plan.project)?;
    let trajectory = project_trajectory(&project)?;
    let catalog = ImageCatalog::for_colorize(&project, &trajectory)?;
    plan.verify_inputs(&catalog)?;
    let dir = plan.tiles_dir();
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    let wants_views = ids.iter().any(|&id| plan.plan.tiles.get(id as usize).is_some_and(|t| !t.views.is_empty()));
    let views = match (&plan.plan.views, gpu) {
        (Some(spec), Some(ctx)) if wants_views => Some(TileViewRenderer::new(plan, spec, ctx)?),
        (Some(spec), None) if wants_views => {
            return Err(Error::InvalidInput(format!(
                "{} asks for the views of {}: rendering them needs a GPU context (wgpu adapter)",
                plan.path.display(),
                spec.job.display()
            )))
        }
        _ => None,
    };
    let mut summary = ShardSummary {
        task,
        tasks,
        tiles: ids.clone(),
        colorized: Vec::new(),
        skipped_done: Vec::new(),
        elapsed_s: 0.0,
    };
    for (n, &id) in ids.iter().enumerate() {
        if valid_marker(plan, id).is_some() {
            summary.skipped_done.push(id);
        } else {
            let tile = plan.plan.tiles.get(id as usize).ok_or_else(|| Error::InvalidInput(format!("no tile {id}")))?;
            run_tile(plan, &project, tile, backend, views.as_ref())?;
            summary.colorized.push(id);
        }
        progress(n + 1, ids.len());
    }
    summary.elapsed_s = started.elapsed().as_secs_f64();
    Ok(summary)
}

/// Colorize one tile and write its output and marker.
fn run_tile(
    plan: &LoadedPlan,
    project: &Project,
    tile: &Tile,
    backend: ResolvedBackend,
    views: Option<&TileViewRenderer>,
) -> Result<TileDone> {
    let started = Instant::now();
    plan.verify_tile_bytes(tile)?;
    let input = &plan.plan.input;
    let mut reader = LasReader::open(input)?;
    let write_options = colorize_write_options(Some(reader.info()));
    let [ctx_a, ctx_b] = tile.context_points;
    let [own_a, own_b] = tile.points;
    reader.seek(ctx_a)?;
    let mut last_time = f64::NEG_INFINITY;
    let mut next = |max: usize| -> Result<Option<StreamChunk>> {
        let at = reader.position();
        // Chunks never straddle the owned run's ends: each is wholly owned or wholly context.
        let stop = [own_a, own_b, ctx_b].into_iter().find(|&b| b > at).unwrap_or(ctx_b);
        if at >= ctx_b {
            return Ok(None);
        }
        let Some(points) = reader.next_chunk((stop - at).min(max as u64) as usize)? else { return Ok(None) };
        check_time_order(input, at, &points, &mut last_time)?;
        Ok(Some(StreamChunk { color: at >= own_a && at < own_b, points }))
    };
    let out = plan.tile_output(tile.id);
    let mut writer = LasWriter::create(&out, write_options)?;
    let options = plan.plan.colorize.clone();
    let colored = colorize_stream(
        project,
        &mut next,
        &mut |c: PointChunk| writer.write_chunk(&c),
        &options,
        backend,
        own_b - own_a,
        &mut |_, _| {},
    )?;
    if colored.points_in != own_b - own_a {
        return Err(Error::InvalidInput(format!(
            "tile {}: coloured {} points, the plan says it owns {}",
            tile.id,
            colored.points_in,
            own_b - own_a
        )));
    }
    writer.finish()?;
    let (output_sha256, output_bytes) = file_sha256(&out)?;
    let views = match views {
        Some(renderer) if !tile.views.is_empty() => renderer.render(tile, &plan.views_dir())?,
        _ => Vec::new(),
    };
    let done = TileDone {
        tile: tile.id,
        plan_sha256: plan.sha256.clone(),
        output: out.file_name().map(PathBuf::from).unwrap_or_default(),
        output_bytes,
        output_sha256,
        points: colored.points_in,
        points_colored: colored.points_colored,
        points_read: ctx_b - ctx_a,
        images_used: colored.images_used,
        backend: colored.backend.clone(),
        elapsed_s: started.elapsed().as_secs_f64(),
        peak_rss_mib: peak_rss_mib(),
        views,
    };
    let text = serde_json::to_string_pretty(&done).map_err(|e| Error::InvalidInput(e.to_string()))?;
    write_bytes_atomically(&plan.tile_marker(tile.id), text.as_bytes())?;
    Ok(done)
}

/// Times must not decrease (the plan's point ranges and colorize's windows assume time order).
fn check_time_order(path: &std::path::Path, first: u64, points: &PointChunk, last: &mut f64) -> Result<()> {
    let times = points.gps_time_s.as_deref().ok_or_else(|| Error::format(path, Some(first), "no GPS time"))?;
    for (i, &t) in times.iter().enumerate() {
        if t.partial_cmp(last).is_none_or(|o| o.is_lt()) {
            return Err(Error::format(
                path,
                Some(first + i as u64),
                format!("GPS time {t} s after {} s: the points are not in time order", *last),
            ));
        }
        *last = t;
    }
    Ok(())
}
