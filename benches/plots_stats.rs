//! Plot trials: canopy statistics of a 1,000-plot field (40 columns x 25 ranges of 6 x 3 m plots)
//! on 3 dates (one synthetic LAZ of ~1.7 M points per date: 50 points/m2 on soil and plant rows of
//! growing height), and the plot pictures (images with the boundary, 3D view, grid) per plot on a
//! simulated 2-date x 2-platform trial.

use std::path::{Path, PathBuf};

use criterion::{Criterion, Throughput};
use georay::apps::plots::datasets::load_datasets;
use georay::apps::plots::layout::{Layout, LayoutCrs, RawPlot};
use georay::apps::plots::stats::{plot_stats, PlotStatsOptions};
use georay::apps::plots::stats_output::DatasetStats;
use georay::gpu::GpuContext;
use georay::io::{LasWriteOptions, LasWriter, PointChunk};
use georay::report::plots_report::{write_plot_report, PlotReportOptions};
use georay::sim::plots::{plant_rows, plot_boundaries, PlotsConfig};
use georay::sim::plots_series::generate_plot_series;
use georay::sim::{SceneKind, SimConfig};
use glam::{DVec2, DVec3};

/// The 1,000-plot field.
fn field() -> PlotsConfig {
    PlotsConfig { length_m: 40.0 * 7.5, ranges: 25, ..PlotsConfig::default() }
}

/// Points on a 0.14 m jittered grid over the field (~50 / m2): on a plant row's top where one
/// stands, else on the soil.
fn write_date(path: &Path, cfg: &PlotsConfig, layout: &Layout) {
    let rows = plant_rows(cfg, &[]);
    let mut rows_of_plot: std::collections::HashMap<String, Vec<_>> = std::collections::HashMap::new();
    for r in &rows {
        rows_of_plot.entry(r.plot_id.to_string()).or_default().push(*r);
    }
    let (lo, hi) = rows.iter().fold((DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)), |a, r| {
        (a.0.min(DVec2::new(r.min_m[0], r.min_m[1]) - 2.0), a.1.max(DVec2::new(r.max_m[0], r.max_m[1]) + 2.0))
    });
    let step = 0.14;
    let mut writer = LasWriter::create(path, LasWriteOptions::default()).unwrap();
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut jitter = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * step
    };
    let mut x = lo.x;
    while x < hi.x {
        let mut positions = Vec::new();
        let mut y = lo.y;
        while y < hi.y {
            let p = DVec2::new(x + jitter(), y + jitter());
            let z = layout
                .plot_at(p)
                .and_then(|i| rows_of_plot.get(&layout.plots[i].id))
                .into_iter()
                .flatten()
                .find(|r| p.x >= r.min_m[0] && p.x <= r.max_m[0] && p.y >= r.min_m[1] && p.y <= r.max_m[1])
                .map_or(0.0, |r| r.max_m[2]);
            positions.push(DVec3::new(p.x, p.y, z));
            y += step;
        }
        writer.write_chunk(&PointChunk { positions_m: positions, ..PointChunk::default() }).unwrap();
        x += step;
    }
    writer.finish().unwrap();
}

fn field_layout(cfg: &PlotsConfig) -> Layout {
    let raw = plot_boundaries(cfg)
        .iter()
        .map(|p| {
            let ([x0, y0], [x1, y1]) = (p.min_xy_m, p.max_xy_m);
            let ring = vec![DVec2::new(x0, y0), DVec2::new(x1, y0), DVec2::new(x1, y1), DVec2::new(x0, y1)];
            RawPlot { id: p.id.to_string(), location: format!("plot {}", p.id), ring }
        })
        .collect();
    Layout::from_mapping_plots(Path::new("field"), raw).unwrap()
}

pub fn bench(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let base = field();
    let layout = field_layout(&base);
    assert_eq!(layout.plots.len(), 1000);
    let files: Vec<PathBuf> = [20.0, 35.0, 50.0]
        .iter()
        .map(|&dap| {
            let path = dir.path().join(format!("dap{dap}.laz"));
            write_date(&path, &PlotsConfig { days_after_planting: dap, ..base }, &layout);
            path
        })
        .collect();
    let points: u64 = files.iter().map(|f| georay::io::open_point_cloud(f).unwrap().point_count()).sum();
    eprintln!("plots bench: 1000 plots, 3 dates, {points} points");
    let mut group = c.benchmark_group("plots");
    group.throughput(Throughput::Elements(points));
    group.bench_function("stats_1000_plots_x3_dates", |b| {
        b.iter(|| {
            for f in &files {
                plot_stats(&layout, std::slice::from_ref(f), &PlotStatsOptions::default()).unwrap();
            }
        })
    });
    group.finish();

    // Pictures of one plot: a 2-date x 2-platform simulated trial.
    let sim = SimConfig {
        scene: SceneKind::Plots,
        length_m: 20.0,
        image_size_px: [640, 400],
        kitti_sequence: false,
        ..SimConfig::default()
    };
    let trial = dir.path().join("trial");
    let series = generate_plot_series(&sim, &[20.0, 40.0], &trial, &mut |_| {}).unwrap();
    let paths: Vec<PathBuf> = series.datasets.iter().map(|d| d.project.clone()).collect();
    let (datasets, frame) = load_datasets(&paths).unwrap();
    let layout = Layout::load(&series.layout, LayoutCrs::Wgs84, frame).unwrap();
    let stats: Vec<DatasetStats> = datasets
        .iter()
        .map(|d| DatasetStats {
            dataset: d.name.clone(),
            date: d.date.clone(),
            platform: d.platform.clone(),
            plots: plot_stats(&layout, &d.lidar_files(), &PlotStatsOptions::default()).unwrap(),
        })
        .collect();
    let plot = layout.find("1000").unwrap();
    let point = DVec3::new(3.0, 6.0, 0.0);
    let ctx = GpuContext::new().map_err(|e| eprintln!("3D views not benched: {e}")).ok();
    let mut group = c.benchmark_group("plots");
    group.throughput(Throughput::Elements(1));
    for (name, ctx) in [("snapshots_per_plot_no_3d", None), ("snapshots_per_plot_with_3d", ctx.as_ref())] {
        if name.ends_with("with_3d") && ctx.is_none() {
            continue;
        }
        let out = dir.path().join(name);
        group.bench_function(name, |b| {
            b.iter(|| {
                let options = PlotReportOptions::default();
                write_plot_report(&datasets, &stats, &layout, plot, point, ctx, &options, &out, &mut |_| {}).unwrap()
            })
        });
    }
    group.finish();
}
