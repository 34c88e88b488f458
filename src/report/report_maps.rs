//! The report's maps of a project's LiDAR: a top view coloured by height with the trajectory over
//! it (drawn on georay-render), and a point-density map (points per square metre per cell).

use std::path::{Path, PathBuf};

use georay_render::overlay::draw_polyline;
use georay_render::{ColorMap, PointCloudRenderer, PointColors, PointScene, RgbaImage, View};
use glam::{DVec3, Vec2, Vec3};
use serde::Serialize;

use super::draw::{render_error, save_png};
use super::report_figure::Figure;
use crate::gpu::GpuContext;
use crate::io::open_point_cloud;
use crate::trajectory::Trajectory;
use crate::Result;

/// Points read per chunk.
const CHUNK_POINTS: usize = 1 << 20;
/// Width of both maps, pixels (height follows the extent, 240..900).
const MAP_WIDTH_PX: u32 = 1200;
/// Smallest density cell, metres.
const DENSITY_CELL_M: f64 = 0.5;
/// The maps frame x and y between these percentiles of the points.
const FRAME_PERCENTILES: (f64, f64) = (0.01, 0.99);
/// Heights below / above these percentiles take the colour map's ends.
const HEIGHT_PERCENTILES: (f64, f64) = (0.02, 0.98);

/// The numbers of the two maps.
#[derive(Debug, Clone, Serialize)]
pub struct MapNumbers {
    /// Points in the files.
    pub points: u64,
    /// Points drawn in the top view (every `stride`-th).
    pub points_drawn: usize,
    pub stride: usize,
    /// Height range of the colour map, metres.
    pub height_min_m: f64,
    pub height_max_m: f64,
    /// Top view scale, metres per pixel.
    pub metres_per_px: f64,
    /// Density cell edge, metres.
    pub cell_m: f64,
    /// Largest and median (over occupied cells) density, points per square metre.
    pub max_density_per_m2: f64,
    pub median_density_per_m2: f64,
    /// Area of the occupied cells, square metres.
    pub occupied_area_m2: f64,
}

struct Streamed {
    total: u64,
    kept: Vec<DVec3>,
    lo: DVec3,
    hi: DVec3,
}

fn stream(files: &[PathBuf], max_drawn: usize) -> Result<Streamed> {
    let mut total = 0u64;
    for f in files {
        total += open_point_cloud(f)?.point_count();
    }
    let stride = (total as usize).div_ceil(max_drawn.max(1)).max(1);
    let (mut kept, mut lo, mut hi, mut seen) = (Vec::new(), DVec3::INFINITY, DVec3::NEG_INFINITY, 0usize);
    for f in files {
        let mut reader = open_point_cloud(f)?;
        while let Some(chunk) = reader.next_chunk(CHUNK_POINTS)? {
            for &p in &chunk.positions_m {
                lo = lo.min(p);
                hi = hi.max(p);
                if seen % stride == 0 {
                    kept.push(p);
                }
                seen += 1;
            }
        }
    }
    Ok(Streamed { total, kept, lo, hi })
}

fn percentile(sorted: &[f64], q: f64) -> f64 {
    sorted.get(((sorted.len().saturating_sub(1)) as f64 * q).round() as usize).copied().unwrap_or(0.0)
}

/// Both maps of `files` (all points counted; at most `max_drawn` drawn), written as
/// `figures/<stem>_top_view.png` and `figures/<stem>_density.png` under `out`. Without a device the
/// top view is skipped (None) and the density map still drawn.
pub fn write_maps(
    ctx: Option<&GpuContext>,
    files: &[PathBuf],
    trajectory: &Trajectory,
    out: &Path,
    stem: &str,
    max_drawn: usize,
) -> Result<(MapNumbers, Vec<Figure>)> {
    let s = stream(files, max_drawn)?;
    if s.kept.is_empty() {
        return Err(crate::Error::InvalidInput(format!("{stem}: the LiDAR files hold no point to map")));
    }
    let stride = (s.total as usize).div_ceil(max_drawn.max(1)).max(1);
    // Framed on the 1st..99th percentile of x and y (plus a margin): a LiDAR's few far returns
    // would otherwise shrink the corridor to a sliver.
    let axis = |f: fn(&DVec3) -> f64| {
        let mut v: Vec<f64> = s.kept.iter().map(f).collect();
        v.sort_by(f64::total_cmp);
        let (a, b) = (percentile(&v, FRAME_PERCENTILES.0), percentile(&v, FRAME_PERCENTILES.1));
        let margin = 0.05 * (b - a).max(1.0);
        (a - margin, b + margin)
    };
    let ((x0, x1), (y0, y1)) = (axis(|p| p.x), axis(|p| p.y));
    let (lo, hi) = (DVec3::new(x0, y0, s.lo.z), DVec3::new(x1, y1, s.hi.z));
    let centre = 0.5 * (lo + hi);
    let extent = (hi - lo).max(DVec3::splat(1.0));
    let height_px = ((f64::from(MAP_WIDTH_PX) * extent.y / extent.x).round() as u32).clamp(240, 900);
    let metres_per_px = (extent.x / f64::from(MAP_WIDTH_PX)).max(extent.y / f64::from(height_px)) * 1.04;
    let mut z: Vec<f64> = s.kept.iter().map(|p| p.z).collect();
    z.sort_by(f64::total_cmp);
    let (z0, z1) = (
        percentile(&z, HEIGHT_PERCENTILES.0),
        percentile(&z, HEIGHT_PERCENTILES.1).max(percentile(&z, HEIGHT_PERCENTILES.0) + 0.01),
    );
    let (numbers_density, density) = density_map(files, lo, extent, height_px)?;
    let mut numbers = MapNumbers {
        points: s.total,
        points_drawn: s.kept.len(),
        stride,
        height_min_m: z0,
        height_max_m: z1,
        metres_per_px,
        ..numbers_density
    };
    let mut figures = Vec::new();
    if let Some(ctx) = ctx {
        let positions: Vec<[f32; 3]> = s.kept.iter().map(|&p| (p - centre).as_vec3().to_array()).collect();
        let values: Vec<f32> = s.kept.iter().map(|p| p.z as f32).collect();
        let mut view = View::top_orthographic(
            MAP_WIDTH_PX,
            height_px,
            Vec2::ZERO,
            metres_per_px as f32,
            (s.lo.z - centre.z) as f32,
            (s.hi.z - centre.z) as f32,
        );
        view.point_size_px = 2.0;
        view.background = [250, 250, 250, 255];
        let colors = PointColors::Scalar { values: &values, map: ColorMap::Turbo, min: z0 as f32, max: z1 as f32 };
        let renderer = PointCloudRenderer::new(&ctx.device);
        let mut image = renderer
            .render(&ctx.device, &ctx.queue, &PointScene { positions: &positions, colors }, &view)
            .map_err(render_error)?;
        let track: Vec<Vec2> = trajectory
            .poses()
            .iter()
            .step_by((trajectory.poses().len() / 2000).max(1))
            .filter_map(|p| view.project_px((p.translation - centre).as_vec3() + Vec3::ZERO).map(|(px, _)| px))
            .collect();
        draw_polyline(&mut image, &track, 5.0, [0, 0, 0, 255]);
        draw_polyline(&mut image, &track, 2.5, [255, 255, 255, 255]);
        let file = format!("figures/{stem}_top_view.png");
        save_png(&out.join(&file), &image)?;
        let caption = format!(
            "Top view: {} of {} points drawn (one in {}), coloured by height from {:.2} m (blue) to {:.2} m (red), {:.3} m per pixel; trajectory in white.",
            numbers.points_drawn, numbers.points, numbers.stride, numbers.height_min_m, numbers.height_max_m, numbers.metres_per_px
        );
        figures.push(Figure::new(&file, caption, &image));
    } else {
        numbers.points_drawn = 0;
    }
    let file = format!("figures/{stem}_density.png");
    save_png(&out.join(&file), &density)?;
    let caption = format!(
        "Point density over {:.2} m cells (viridis, log scale; white: no point; far returns outside the frame left out): largest {:.1} points/m^2, median {:.1} points/m^2 over {:.0} m^2 occupied.",
        numbers.cell_m, numbers.max_density_per_m2, numbers.median_density_per_m2, numbers.occupied_area_m2
    );
    figures.push(Figure::new(&file, caption, &density));
    Ok((numbers, figures))
}

/// Points per `cell_m` cell over every point of `files` (cells of at least DENSITY_CELL_M and 4
/// pixels), drawn on a map `MAP_WIDTH_PX` wide.
fn density_map(files: &[PathBuf], lo: DVec3, extent: DVec3, height_px: u32) -> Result<(MapNumbers, RgbaImage)> {
    let pixel_m = (extent.x / f64::from(MAP_WIDTH_PX)).max(extent.y / f64::from(height_px)) * 1.0001;
    let cell_m = (4.0 * pixel_m).max(DENSITY_CELL_M);
    let (gw, gh) = ((extent.x / cell_m).ceil().max(1.0) as usize, (extent.y / cell_m).ceil().max(1.0) as usize);
    let mut counts = vec![0u32; gw * gh];
    for f in files {
        let mut reader = open_point_cloud(f)?;
        while let Some(chunk) = reader.next_chunk(CHUNK_POINTS)? {
            for p in &chunk.positions_m {
                let (fx, fy) = ((p.x - lo.x) / cell_m, (p.y - lo.y) / cell_m);
                if !(fx >= 0.0 && fy >= 0.0 && fx < gw as f64 && fy < gh as f64) {
                    continue; // outside the frame
                }
                let k = fy as usize * gw + fx as usize;
                counts[k] = counts[k].saturating_add(1);
            }
        }
    }
    let area = cell_m * cell_m;
    let mut occupied: Vec<u32> = counts.iter().copied().filter(|&c| c > 0).collect();
    occupied.sort_unstable();
    let max = occupied.last().copied().unwrap_or(0);
    let median = occupied.get(occupied.len() / 2).copied().unwrap_or(0);
    let log_max = (f64::from(max) + 1.0).ln().max(1e-9);
    let mut image = RgbaImage::new(MAP_WIDTH_PX, height_px, [255, 255, 255, 255]);
    for py in 0..height_px {
        for px in 0..MAP_WIDTH_PX {
            // Pixel centre to cell; image rows go down, north goes up.
            let (x, y) = ((f64::from(px) + 0.5) * pixel_m, (f64::from(height_px - py) - 0.5) * pixel_m);
            let (i, j) = ((x / cell_m) as usize, (y / cell_m) as usize);
            let c = if i < gw && j < gh { counts[j * gw + i] } else { 0 };
            if c > 0 {
                let v = ((f64::from(c) + 1.0).ln() / log_max) as f32;
                image.set_pixel(px, py, ColorMap::Viridis.map(v, 0.0, 1.0));
            }
        }
    }
    let numbers = MapNumbers {
        points: 0,
        points_drawn: 0,
        stride: 1,
        height_min_m: 0.0,
        height_max_m: 0.0,
        metres_per_px: pixel_m,
        cell_m,
        max_density_per_m2: f64::from(max) / area,
        median_density_per_m2: f64::from(median) / area,
        occupied_area_m2: occupied.len() as f64 * area,
    };
    Ok((numbers, image))
}
