//! The report's plot section (`georay report --layout FILE`): the report's projects read as the
//! datasets of a trial (one per date and platform), statistics of every plot of the layout for each,
//! a chart of canopy height per plot and date, and one plot drawn as `georay plots` draws it (the
//! growth grid of its images across dates).

use std::path::{Path, PathBuf};

use serde::Serialize;

use super::chart::{LineChart, Series, PALETTE};
use super::draw::save_png;
use super::plots_report::{write_plot_report, PlotReportOptions};
use super::report_figure::Figure;
use crate::apps::plots::datasets::load_datasets;
use crate::apps::plots::layout::{Layout, LayoutCrs};
use crate::apps::plots::selection::{resolve, Selection};
use crate::apps::plots::stats::{plot_stats, PlotStatsOptions};
use crate::apps::plots::stats_output::DatasetStats;
use crate::gpu::GpuContext;
use crate::{Error, Result};

/// Rows (plot x dataset) shown on the page; all are in report.json.
pub const ROWS_LISTED: usize = 60;

/// One dataset's totals over the layout.
#[derive(Debug, Clone, Serialize)]
pub struct DatasetTotals {
    pub dataset: String,
    pub date: String,
    pub platform: String,
    pub points_in_plots: u64,
    /// Plots holding at least one point.
    pub plots_with_points: usize,
    /// Mean over the plots that have one, metres / fraction.
    pub mean_height_p95_m: Option<f64>,
    pub mean_canopy_cover: Option<f64>,
}

/// One plot in one dataset.
#[derive(Debug, Clone, Serialize)]
pub struct PlotRow {
    pub plot_id: String,
    pub date: String,
    pub platform: String,
    pub points: u64,
    pub height_p50_m: Option<f64>,
    pub height_p95_m: Option<f64>,
    pub canopy_cover: Option<f64>,
}

/// The section.
#[derive(Debug, Clone, Serialize)]
pub struct PlotsSection {
    pub layout: PathBuf,
    pub plots: usize,
    pub datasets: Vec<DatasetTotals>,
    /// Plot by plot, dataset by dataset (layout order, then the projects' order).
    pub rows: Vec<PlotRow>,
    /// The plot drawn across dates: the one with the most points over every dataset.
    pub plot_drawn: String,
    pub figures: Vec<Figure>,
}

fn mean(values: impl Iterator<Item = f64>) -> Option<f64> {
    let v: Vec<f64> = values.collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// The plot section over `projects` (the trial's datasets, one mapping frame) and `layout_path`
/// in `crs`; pictures under `out/figures/plots/` (3D views only with a device).
pub fn plots_section(
    ctx: Option<&GpuContext>,
    projects: &[PathBuf],
    layout_path: &Path,
    crs: LayoutCrs,
    out: &Path,
    progress: &mut dyn FnMut(&str),
) -> Result<PlotsSection> {
    let (datasets, frame) = load_datasets(projects)?;
    let layout = Layout::load(layout_path, crs, frame)?;
    let options = PlotStatsOptions::default();
    let mut stats = Vec::with_capacity(datasets.len());
    for d in &datasets {
        progress(&format!("plot statistics of {}", d.name));
        let plots = plot_stats(&layout, &d.lidar_files(), &options)?;
        stats.push(DatasetStats { dataset: d.name.clone(), date: d.date.clone(), platform: d.platform.clone(), plots });
    }
    let total_points = |plot: usize| stats.iter().map(|s| s.plots.get(plot).map_or(0, |p| p.points)).sum::<u64>();
    let best = (0..layout.plots.len()).max_by(|&a, &b| total_points(a).cmp(&total_points(b)).then(b.cmp(&a)));
    let Some(best) = best.filter(|&b| total_points(b) > 0) else {
        return Err(Error::InvalidInput(format!(
            "{}: no LiDAR point of the {} datasets falls in any of its {} plots: is the layout in the datasets' place \
             and CRS?",
            layout_path.display(),
            datasets.len(),
            layout.plots.len()
        )));
    };
    let totals = stats
        .iter()
        .map(|s| DatasetTotals {
            dataset: s.dataset.clone(),
            date: s.date.clone(),
            platform: s.platform.clone(),
            points_in_plots: s.plots.iter().map(|p| p.points).sum(),
            plots_with_points: s.plots.iter().filter(|p| p.points > 0).count(),
            mean_height_p95_m: mean(s.plots.iter().filter_map(|p| p.height_p95_m)),
            mean_canopy_cover: mean(s.plots.iter().filter_map(|p| p.canopy_cover)),
        })
        .collect();
    let mut rows = Vec::new();
    for plot in 0..layout.plots.len() {
        for s in &stats {
            let Some(p) = s.plots.get(plot) else { continue };
            rows.push(PlotRow {
                plot_id: p.plot_id.clone(),
                date: s.date.clone(),
                platform: s.platform.clone(),
                points: p.points,
                height_p50_m: p.height_p50_m,
                height_p95_m: p.height_p95_m,
                canopy_cover: p.canopy_cover,
            });
        }
    }
    let dir = out.join("figures").join("plots");
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    let mut figures = vec![height_chart(&stats, &dir, out)?];
    let ground_z = |plot: usize| mean(stats.iter().filter_map(|s| s.plots.get(plot).and_then(|p| p.ground_z_m)));
    let (plot, point) = resolve(&layout, &Selection::Plot(layout.plots[best].id.clone()), ground_z)?;
    progress(&format!("plot {} across dates", layout.plots[plot].id));
    let drawn =
        write_plot_report(&datasets, &stats, &layout, plot, point, ctx, &PlotReportOptions::default(), &dir, progress)?;
    let heights: Vec<String> = stats
        .iter()
        .map(|s| {
            let h = s.plots[plot].height_p95_m.map_or("-".into(), |h| format!("{h:.2} m"));
            format!("{} {} {h}", s.date, s.platform)
        })
        .collect();
    let caption = format!(
        "Plot {} (most points) across dates and platforms, boundary drawn in each image; canopy height p95: {}.",
        drawn.plot_id,
        heights.join(", ")
    );
    figures.push(Figure::from_png(out, &drawn.grid_png, caption)?);
    for v in &drawn.views3d {
        let caption = format!("Plot {} on {}: 3D view, {} points drawn.", drawn.plot_id, v.date, v.points_drawn);
        figures.push(Figure::from_png(out, &v.png, caption)?);
    }
    Ok(PlotsSection {
        layout: layout_path.to_path_buf(),
        plots: layout.plots.len(),
        datasets: totals,
        rows,
        plot_drawn: drawn.plot_id,
        figures,
    })
}

/// Canopy height p95 per plot (layout order), one line per dataset.
fn height_chart(stats: &[DatasetStats], dir: &Path, out: &Path) -> Result<Figure> {
    let series: Vec<Series> = stats
        .iter()
        .enumerate()
        .map(|(k, s)| Series {
            label: format!("{} {}", s.date, s.platform),
            color: PALETTE[k % PALETTE.len()],
            points: s.plots.iter().enumerate().filter_map(|(i, p)| p.height_p95_m.map(|h| [i as f64, h])).collect(),
        })
        .collect();
    let chart = LineChart {
        title: "Canopy height p95 per plot".into(),
        x_label: "plot (layout order)".into(),
        y_label: "height above ground, m".into(),
        series,
        equal_aspect: false,
        width_px: 1000,
        height_px: 420,
    };
    let image = chart.draw()?;
    let png = dir.join("canopy_height_p95.png");
    save_png(&png, &image)?;
    let means: Vec<String> = stats
        .iter()
        .map(|s| {
            let m = mean(s.plots.iter().filter_map(|p| p.height_p95_m));
            format!("{} {} {}", s.date, s.platform, m.map_or("-".into(), |m| format!("{m:.2} m")))
        })
        .collect();
    Figure::from_png(
        out,
        &png,
        format!("Canopy height p95 of every plot, one line per dataset; means: {}.", means.join(", ")),
    )
}
