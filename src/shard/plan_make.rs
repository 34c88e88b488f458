//! `georay plan`: cut the corridor into tiles along the trajectory, find each tile's points (a run
//! of the time-ordered LAS/LAZ, located with its chunk table), context, images and cost, balance
//! the tiles over the tasks and record the hashes of every input.

use std::path::{Path, PathBuf};

use glam::DVec3;

use super::assign::{balance, predicted_cpu_s};
use super::fingerprint::range_sha256;
use super::plan_file::{input_hashes, Cost, Plan, Tile, PLAN_FORMAT};
use super::plan_tiles::{box_samples, Stations};
use super::tile_views::assign_views;
use crate::fusion::colorize::{check_options, ColorizeOptions};
use crate::fusion::image_catalog::ImageCatalog;
use crate::fusion::sensors::project_trajectory;
use crate::io::{las_chunk_index, write_bytes_atomically, LasChunkIndex};
use crate::project::Project;
use crate::{Error, Result};

/// Extra context read beyond the windows, seconds: points at exactly a window's end are read (more
/// context never changes an answer: depth maps and candidates filter by time themselves).
const CONTEXT_MARGIN_S: f64 = 1e-3;

/// Options of [`make_plan`].
#[derive(Debug, Clone)]
pub struct PlanOptions {
    /// Tile length along the trajectory, metres.
    pub tile_m: f64,
    /// Buffer on each side: its points feed occlusion and image choice, never the output. The
    /// colorize time windows (`time_window_s + occluder_window_s` of driving) are always read too,
    /// whatever the buffer, since colorize's answer depends on them.
    pub buffer_m: f64,
    /// Number of tasks; None: one per tile.
    pub tasks: Option<usize>,
    /// LAS/LAZ to colorize; None: the project's first LiDAR file.
    pub input: Option<PathBuf>,
    pub colorize: ColorizeOptions,
    /// Spacing of the box samples an image's frustum is tested with, metres.
    pub frustum_step_m: f64,
    /// A render job (`georay render`'s TOML, drawing this project) whose views run-shard renders
    /// with the tiles, each view with the tile nearest its anchor.
    pub views: Option<PathBuf>,
}

impl Default for PlanOptions {
    fn default() -> Self {
        Self {
            tile_m: 100.0,
            buffer_m: 30.0,
            tasks: None,
            input: None,
            colorize: ColorizeOptions::default(),
            frustum_step_m: 5.0,
            views: None,
        }
    }
}

fn absolute(path: &Path) -> Result<PathBuf> {
    std::fs::canonicalize(path).map_err(|e| Error::io(path, e))
}

/// Plan the colorization of `project_path`'s corridor and write the plan to `out` (atomically).
pub fn make_plan(project_path: &Path, options: &PlanOptions, out: &Path) -> Result<Plan> {
    check_options(&options.colorize)?;
    let finite = options.tile_m.is_finite() && options.buffer_m.is_finite();
    if !finite || options.tile_m <= 0.0 || options.buffer_m < 0.0 {
        return Err(Error::InvalidInput(format!(
            "--tile-m must be > 0 and --buffer-m >= 0 (finite), got {} and {}",
            options.tile_m, options.buffer_m
        )));
    }
    if options.tasks == Some(0) {
        return Err(Error::InvalidInput("--tasks must be at least 1".into()));
    }
    let project_path = absolute(project_path)?;
    let project = Project::load(&project_path)?;
    let input = match &options.input {
        Some(p) => p.clone(),
        None => project.lidars.first().and_then(|l| l.paths.first()).cloned().ok_or_else(|| Error::Config {
            path: project_path.clone(),
            message: "no LiDAR file in the project; pass --input".into(),
        })?,
    };
    let input = absolute(&input)?;
    let trajectory = project_trajectory(&project)?;
    let catalog = ImageCatalog::for_colorize(&project, &trajectory)?;
    let stations = Stations::new(&trajectory)?;
    let index = las_chunk_index(&input)?;
    let mut tiles = cut_tiles(&stations, &index, &catalog, options)?;
    let views = match &options.views {
        Some(job) => Some(assign_views(job, &project_path, &mut tiles)?),
        None => None,
    };
    let task_count = options.tasks.unwrap_or(tiles.len().max(1));
    if task_count > tiles.len() {
        return Err(Error::InvalidInput(format!(
            "--tasks {task_count} but the corridor has {} tiles with points: use at most {} tasks or shorter tiles",
            tiles.len(),
            tiles.len()
        )));
    }
    let costs: Vec<Cost> = tiles.iter().map(|t| t.cost).collect();
    let mut totals = Cost::default();
    costs.iter().for_each(|c| totals.add(c));
    let chunk_bytes = [tiles.first().map_or(0, |t| t.bytes[0]), tiles.iter().map(|t| t.bytes[1]).max().unwrap_or(0)];
    let plan = Plan {
        format: PLAN_FORMAT.into(),
        inputs: input_hashes(&project_path, &input, &catalog, chunk_bytes)?,
        project: project_path,
        input,
        tile_m: options.tile_m,
        buffer_m: options.buffer_m,
        colorize: options.colorize.clone(),
        point_count: index.point_count,
        length_m: stations.length_m(),
        tasks: balance(&costs, task_count),
        tiles,
        totals,
        views,
    };
    let text = serde_json::to_string_pretty(&plan).map_err(|e| Error::InvalidInput(e.to_string()))?;
    write_bytes_atomically(out, text.as_bytes())?;
    Ok(plan)
}

/// The tiles with points, ids from 0 in trajectory order.
fn cut_tiles(stations: &Stations, index: &LasChunkIndex, catalog: &ImageCatalog, o: &PlanOptions) -> Result<Vec<Tile>> {
    let (tw, ow) = (o.colorize.time_window_s, o.colorize.context_s() - o.colorize.time_window_s);
    let n_tiles = ((stations.length_m() / o.tile_m).ceil() as usize).max(1);
    let (span_lo, span_hi) = stations.span_s();
    let boundary_time = |k: usize| match k {
        0 => span_lo,
        k if k >= n_tiles => span_hi,
        k => stations.time_at(k as f64 * o.tile_m),
    };
    // Owned runs: the first point at or after each boundary's time (the ends own everything beyond).
    let mut starts = vec![0u64];
    for k in 1..n_tiles {
        starts.push(index.first_at_or_after(boundary_time(k))?.max(*starts.last().unwrap_or(&0)));
    }
    starts.push(index.point_count);
    let mut tiles = Vec::new();
    for k in 0..n_tiles {
        let (own_a, own_b) = (starts[k], starts[k + 1]);
        if own_a == own_b {
            continue;
        }
        let (t0, t1) = (boundary_time(k), boundary_time(k + 1));
        let (s0, s1) = (k as f64 * o.tile_m, ((k + 1) as f64 * o.tile_m).min(stations.length_m()));
        let ctx_a = match k {
            0 => 0,
            _ => index
                .first_at_or_after((t0 - tw - ow).min(stations.time_at(s0 - o.buffer_m)) - CONTEXT_MARGIN_S)?
                .min(own_a),
        };
        let ctx_b = match k + 1 {
            k1 if k1 >= n_tiles => index.point_count,
            _ => index
                .first_at_or_after((t1 + tw + ow).max(stations.time_at(s1 + o.buffer_m)) + CONTEXT_MARGIN_S)?
                .max(own_b),
        };
        let chunks = index.chunks_of(ctx_a, ctx_b);
        let byte = |i: usize| index.chunks.get(i).map(|c| (c.byte_start, c.byte_start + c.byte_count));
        let bytes = match (byte(chunks.start), chunks.end.checked_sub(1).and_then(byte)) {
            (Some((a, _)), Some((_, b))) => [a, b],
            _ => return Err(Error::format(&index.path, Some(ctx_a), "no chunk holds the tile's points")),
        };
        let (lo, hi) = stations.bbox(t0, t1, o.buffer_m);
        let window =
            [if k == 0 { f64::NEG_INFINITY } else { t0 - tw }, if k + 1 >= n_tiles { f64::INFINITY } else { t1 + tw }];
        let (images, pixels) = tile_images(catalog, lo, hi, window, o.frustum_step_m);
        let (points, points_read) = (own_b - own_a, ctx_b - ctx_a);
        tiles.push(Tile {
            id: tiles.len() as u32,
            station_m: [s0, s1],
            time_s: [t0, t1],
            points: [own_a, own_b],
            context_points: [ctx_a, ctx_b],
            chunks: [chunks.start, chunks.end],
            bytes,
            bytes_sha256: range_sha256(&index.path, bytes[0], bytes[1])?,
            bbox_min_m: lo.to_array(),
            bbox_max_m: hi.to_array(),
            cost: Cost {
                points,
                points_read,
                images: images.len() as u64,
                pixels,
                predicted_cpu_s: predicted_cpu_s(points, points_read, pixels),
            },
            images,
            views: Vec::new(),
        });
    }
    Ok(tiles)
}

/// The catalogue ids of the images taken within `window_s` whose frustum holds a sample of the box
/// `lo..hi`, and their pixel count.
pub fn tile_images(catalog: &ImageCatalog, lo: DVec3, hi: DVec3, window_s: [f64; 2], step_m: f64) -> (Vec<u32>, u64) {
    let samples = box_samples(lo, hi, step_m);
    let images: Vec<u32> = (0u32..)
        .zip(&catalog.images)
        .filter(|(_, im)| im.trajectory_time_s >= window_s[0] && im.trajectory_time_s <= window_s[1])
        .filter(|(_, im)| {
            let camera = &catalog.cameras[im.camera_index].camera;
            samples.iter().any(|p| camera.project(im.camera_from_world.transform_point(*p)).is_ok())
        })
        .map(|(id, _)| id)
        .collect();
    let pixels = images
        .iter()
        .map(|&id| {
            let c = &catalog.cameras[catalog.images[id as usize].camera_index].camera;
            u64::from(c.width_px) * u64::from(c.height_px)
        })
        .sum();
    (images, pixels)
}
