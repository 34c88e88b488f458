//! A plan on paper (`georay plan --estimate-points-per-s R`): the tiles of a corridor from its
//! trajectory and image timestamps alone (`georay sim --trajectory-only`), points estimated from
//! the scan rate, and the cost model's totals: points, images, CPU-hours and GPU-hours, split by
//! stage so the bottleneck shows. Not runnable (no point ranges, no hashes).

use std::path::Path;

use serde::Serialize;

use super::assign::{balance, predicted_cpu_s, CPU_S_PER_PIXEL, CPU_S_PER_POINT_COLORED, CPU_S_PER_POINT_READ};
use super::plan_file::Cost;
use super::plan_make::{tile_images, PlanOptions};
use super::plan_tiles::Stations;
use crate::fusion::image_catalog::ImageCatalog;
use crate::fusion::sensors::project_trajectory;
use crate::io::write_bytes_atomically;
use crate::project::Project;
use crate::{Error, Result};

/// Bytes per point of the LAZ input (the simulated VLP-16 corridor: 9.7 bytes a point).
pub const LAZ_BYTES_PER_POINT: f64 = 9.7;
/// Bytes per pixel of the PNG images (the simulated corridor: ~1.2).
pub const IMAGE_BYTES_PER_PIXEL: f64 = 1.2;
/// Serial merge into one file: LAZ decode (~5 M points/s) + encode (~3.8 M points/s), seconds a point.
pub const MERGE_S_PER_POINT: f64 = 1.0 / 5.0e6 + 1.0 / 3.8e6;

/// One tile on paper.
#[derive(Debug, Clone, Serialize)]
pub struct PaperTile {
    pub id: u32,
    pub station_m: [f64; 2],
    pub time_s: [f64; 2],
    pub cost: Cost,
}

/// The paper plan's totals, by stage.
#[derive(Debug, Clone, Serialize)]
pub struct PaperPlan {
    pub length_m: f64,
    pub duration_s: f64,
    pub points_per_s: f64,
    pub tile_m: f64,
    pub buffer_m: f64,
    pub tiles: usize,
    pub tasks: usize,
    pub totals: Cost,
    /// Points read per point owned (buffers and colorize windows).
    pub read_factor: f64,
    /// Image decodes per distinct image (an image near a tile boundary is decoded by both tiles).
    pub image_decode_factor: f64,
    pub images_distinct: u64,
    pub cpu_hours_laz_decode: f64,
    pub cpu_hours_image_decode: f64,
    pub cpu_hours_colorize: f64,
    /// All on CPUs (the rayon twins).
    pub cpu_hours_total: f64,
    /// With GPUs: colour stage on the GPU at the measured `gpu_s_per_point_colored`; None when no
    /// GPU measurement was given (no factor is assumed).
    pub gpu_hours: Option<f64>,
    /// GPU seconds per coloured point the GPU-hours use (measured on a GPU: a sample tile's
    /// `elapsed_s / points_colored` from `georay run-shard --backend gpu`).
    pub gpu_s_per_point_colored: Option<f64>,
    /// With GPUs, what stays on the CPUs (LAZ and image decode): a lower bound of the CPU-hours
    /// whatever the GPU.
    pub cpu_hours_with_gpu: f64,
    /// Slowest task, hours (the wall time with every task running at once on 2-core workers).
    pub makespan_hours: f64,
    /// The serial merge into one file, hours (per-tile LAZ + index skip it).
    pub merge_hours: f64,
    pub laz_input_gb: f64,
    pub laz_read_gb: f64,
    pub images_gb: f64,
    pub tile_costs: Vec<PaperTile>,
}

/// Plan `project_path`'s corridor on paper at `points_per_s`, write it to `out` and return it.
/// `gpu_s_per_point_colored`: a GPU measurement of the colour stage (None: GPU-hours unknown).
pub fn estimate_plan(
    project_path: &Path,
    options: &PlanOptions,
    points_per_s: f64,
    gpu_s_per_point_colored: Option<f64>,
    out: &Path,
) -> Result<PaperPlan> {
    if !(points_per_s.is_finite() && points_per_s > 0.0 && options.tile_m > 0.0 && options.buffer_m >= 0.0) {
        return Err(Error::InvalidInput("--estimate-points-per-s and --tile-m must be > 0, --buffer-m >= 0".into()));
    }
    if gpu_s_per_point_colored.is_some_and(|s| !(s.is_finite() && s > 0.0)) {
        return Err(Error::InvalidInput("--gpu-s-per-point must be > 0 (finite)".into()));
    }
    let project = Project::load(project_path)?;
    let trajectory = project_trajectory(&project)?;
    let catalog = ImageCatalog::from_timestamps(&project, &trajectory)?;
    let stations = Stations::new(&trajectory)?;
    let (tw, ow) = (options.colorize.time_window_s, options.colorize.context_s() - options.colorize.time_window_s);
    let n_tiles = ((stations.length_m() / options.tile_m).ceil() as usize).max(1);
    let (lo_s, hi_s) = stations.span_s();
    let time = |k: usize| if k >= n_tiles { hi_s } else { stations.time_at(k as f64 * options.tile_m) };
    let mut tiles = Vec::with_capacity(n_tiles);
    let mut used = std::collections::BTreeSet::new();
    for k in 0..n_tiles {
        let (t0, t1) = (if k == 0 { lo_s } else { time(k) }, time(k + 1));
        let (s0, s1) = (k as f64 * options.tile_m, ((k + 1) as f64 * options.tile_m).min(stations.length_m()));
        let c0 = (t0 - tw - ow).min(stations.time_at(s0 - options.buffer_m)).max(lo_s);
        let c1 = (t1 + tw + ow).max(stations.time_at(s1 + options.buffer_m)).min(hi_s);
        let (lo, hi) = stations.bbox(t0, t1, options.buffer_m);
        let (images, pixels) = tile_images(&catalog, lo, hi, [t0 - tw, t1 + tw], options.frustum_step_m);
        used.extend(images.iter().copied());
        let points = ((t1 - t0) * points_per_s).round() as u64;
        let points_read = ((c1 - c0) * points_per_s).round() as u64;
        let cost = Cost {
            points,
            points_read,
            images: images.len() as u64,
            pixels,
            predicted_cpu_s: predicted_cpu_s(points, points_read, pixels),
        };
        tiles.push(PaperTile { id: k as u32, station_m: [s0, s1], time_s: [t0, t1], cost });
    }
    let costs: Vec<Cost> = tiles.iter().map(|t| t.cost).collect();
    let tasks = balance(&costs, options.tasks.unwrap_or(n_tiles).max(1));
    let mut totals = Cost::default();
    costs.iter().for_each(|c| totals.add(c));
    let makespan_s =
        tasks.iter().map(|ids| ids.iter().map(|&i| costs[i as usize].predicted_cpu_s).sum::<f64>()).fold(0.0, f64::max);
    let h = |s: f64| s / 3600.0;
    let (decode, image, color) = (
        h(totals.points_read as f64 * CPU_S_PER_POINT_READ),
        h(totals.pixels as f64 * CPU_S_PER_PIXEL),
        h(totals.points as f64 * CPU_S_PER_POINT_COLORED),
    );
    let distinct_pixels: u64 = used
        .iter()
        .map(|&id| {
            let c = &catalog.cameras[catalog.images[id as usize].camera_index].camera;
            u64::from(c.width_px) * u64::from(c.height_px)
        })
        .sum();
    let plan = PaperPlan {
        length_m: stations.length_m(),
        duration_s: hi_s - lo_s,
        points_per_s,
        tile_m: options.tile_m,
        buffer_m: options.buffer_m,
        tiles: tiles.len(),
        tasks: tasks.len(),
        read_factor: totals.points_read as f64 / totals.points.max(1) as f64,
        image_decode_factor: totals.images as f64 / used.len().max(1) as f64,
        images_distinct: used.len() as u64,
        cpu_hours_laz_decode: decode,
        cpu_hours_image_decode: image,
        cpu_hours_colorize: color,
        cpu_hours_total: decode + image + color,
        gpu_hours: gpu_s_per_point_colored.map(|s| h(totals.points as f64 * s)),
        gpu_s_per_point_colored,
        cpu_hours_with_gpu: decode + image,
        makespan_hours: h(makespan_s) / 2.0,
        merge_hours: h(totals.points as f64 * MERGE_S_PER_POINT),
        laz_input_gb: totals.points as f64 * LAZ_BYTES_PER_POINT / 1e9,
        laz_read_gb: totals.points_read as f64 * LAZ_BYTES_PER_POINT / 1e9,
        images_gb: distinct_pixels as f64 * IMAGE_BYTES_PER_PIXEL / 1e9,
        totals,
        tile_costs: tiles,
    };
    let text = serde_json::to_string_pretty(&plan).map_err(|e| Error::InvalidInput(e.to_string()))?;
    write_bytes_atomically(out, text.as_bytes())?;
    Ok(plan)
}
