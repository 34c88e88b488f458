//! Canopy statistics of every plot of a layout from a dataset's LiDAR, streamed in two passes
//! (ground model, then heights into per-plot histograms), so memory holds one chunk of points,
//! the ground grid and a fixed-size histogram per plot, never the cloud.

use std::path::PathBuf;

use glam::DVec2;
use rayon::prelude::*;
use serde::Serialize;

use super::ground::GroundGrid;
use super::histogram::HeightHistogram;
use super::layout::Layout;
use crate::io::open_point_cloud;
use crate::Result;

/// Statistics settings (none of them changes which points are read; chunking never changes
/// the answer).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PlotStatsOptions {
    /// Ground grid cell, metres.
    pub ground_cell_m: f64,
    /// Points at least this high above the ground are canopy, metres.
    pub canopy_min_height_m: f64,
    /// Height histogram bin, metres (percentiles are within half a bin of exact).
    pub histogram_bin_m: f64,
    /// Heights above this go into the histogram's top bin, metres.
    pub max_height_m: f64,
    /// Points read per chunk.
    pub chunk_points: usize,
}

impl Default for PlotStatsOptions {
    fn default() -> Self {
        Self {
            ground_cell_m: 1.0,
            canopy_min_height_m: 0.05,
            histogram_bin_m: 0.005,
            max_height_m: 12.0,
            chunk_points: 1 << 20,
        }
    }
}

/// One plot's numbers for one dataset. Values that do not exist (no point, no canopy) are None
/// (empty in CSV, null in JSON), never NaN.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlotStats {
    pub plot_id: String,
    pub area_m2: f64,
    /// LiDAR points inside the plot.
    pub points: u64,
    /// Points per square metre.
    pub density_per_m2: f64,
    /// Points at least `canopy_min_height_m` above the ground.
    pub canopy_points: u64,
    /// canopy_points / points.
    pub canopy_cover: Option<f64>,
    /// Mean ground-model height under the plot's points, metres (mapping frame z).
    pub ground_z_m: Option<f64>,
    /// Canopy height percentiles above the ground model (canopy points only), metres.
    pub height_p50_m: Option<f64>,
    pub height_p90_m: Option<f64>,
    pub height_p95_m: Option<f64>,
    pub height_p99_m: Option<f64>,
}

/// Per-plot statistics of the points of `lidar_files` (any format georay reads), in layout order.
pub fn plot_stats(layout: &Layout, lidar_files: &[PathBuf], options: &PlotStatsOptions) -> Result<Vec<PlotStats>> {
    let (lo, hi) = layout.bounds();
    let margin = DVec2::splat(2.0 * options.ground_cell_m);
    let mut ground = GroundGrid::new(lo - margin, hi + margin, options.ground_cell_m);
    // Pass 1: the ground model (lowest point per cell).
    for path in lidar_files {
        let mut reader = open_point_cloud(path)?;
        while let Some(chunk) = reader.next_chunk(options.chunk_points)? {
            chunk.positions_m.iter().for_each(|p| ground.add(*p));
        }
    }
    ground.finish();
    // Pass 2: each point's plot and height bin.
    let bins = (options.max_height_m / options.histogram_bin_m).ceil().max(1.0) as usize + 1;
    let n = layout.plots.len();
    let mut histograms: Vec<HeightHistogram> = vec![HeightHistogram::new(options.histogram_bin_m, bins); n];
    let (mut points, mut ground_sum_m, mut ground_count) = (vec![0u64; n], vec![0.0f64; n], vec![0u64; n]);
    for path in lidar_files {
        let mut reader = open_point_cloud(path)?;
        while let Some(chunk) = reader.next_chunk(options.chunk_points)? {
            let located: Vec<Option<(u32, Option<f64>)>> = chunk
                .positions_m
                .par_iter()
                .map(|p| {
                    let plot = layout.plot_at(p.truncate())?;
                    let height_m = ground.ground_z_m(p.truncate()).map(|g| p.z - g);
                    Some((plot as u32, height_m))
                })
                .collect();
            for (p, found) in chunk.positions_m.iter().zip(located) {
                let Some((plot, height)) = found else { continue };
                let i = plot as usize;
                points[i] += 1;
                if let Some(h) = height {
                    ground_sum_m[i] += p.z - h;
                    ground_count[i] += 1;
                    if h >= options.canopy_min_height_m {
                        histograms[i].add(h);
                    }
                }
            }
        }
    }
    Ok(layout
        .plots
        .iter()
        .enumerate()
        .map(|(i, plot)| {
            let h = &histograms[i];
            PlotStats {
                plot_id: plot.id.clone(),
                area_m2: plot.area_m2,
                points: points[i],
                density_per_m2: points[i] as f64 / plot.area_m2,
                canopy_points: h.total,
                canopy_cover: (points[i] > 0).then(|| h.total as f64 / points[i] as f64),
                ground_z_m: (ground_count[i] > 0).then(|| ground_sum_m[i] / ground_count[i] as f64),
                height_p50_m: h.percentile_m(0.50),
                height_p90_m: h.percentile_m(0.90),
                height_p95_m: h.percentile_m(0.95),
                height_p99_m: h.percentile_m(0.99),
            }
        })
        .collect())
}
