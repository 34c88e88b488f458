//! `georay plots` output beyond the statistics: for each dataset (date and platform) the images
//! that see the selected point, nearest first, with the plot boundary; a 3D view per date; the
//! growth grid (rows dates, columns platforms); `plot.json` describing all of it.

use std::path::{Path, PathBuf};

use glam::{DVec3, Vec3};
use serde::Serialize;

use super::draw::font;
use super::plots_grid::{grid_picture, GridCell, CELL_SIZE_PX};
use super::plots_snapshots::{caption, plot_crop, plot_image, save_plot_png, PlotImage};
use super::plots_view3d::{points_near_plot, render_plot_view};
use super::snapshots::snapshot_name;
use crate::apps::plots::datasets::PlotDataset;
use crate::apps::plots::layout::Layout;
use crate::apps::plots::stats_output::DatasetStats;
use crate::fusion::backproject::{backproject_in, BackprojectOptions};
use crate::fusion::image_catalog::ImageCatalog;
use crate::gpu::GpuContext;
use crate::Result;

/// Settings of the plot pictures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlotReportOptions {
    /// Images written per dataset (the nearest that see the point).
    pub images_per_dataset: usize,
    /// Images whose centre is farther from the point are not considered, metres.
    pub max_range_m: f64,
}

impl Default for PlotReportOptions {
    fn default() -> Self {
        Self { images_per_dataset: 3, max_range_m: 60.0 }
    }
}

/// One written image of the plot.
#[derive(Debug, Clone, Serialize)]
pub struct PlotImageFile {
    pub png: PathBuf,
    /// The dataset's image file it was drawn on.
    pub source: PathBuf,
    #[serde(flatten)]
    pub info: PlotImage,
}

/// A dataset's part of the report.
#[derive(Debug, Clone, Serialize)]
pub struct DatasetImages {
    pub dataset: String,
    pub date: String,
    pub platform: String,
    /// Images of this dataset that see the point (all of them, before the cut to
    /// `images_per_dataset`).
    pub images_seeing_point: usize,
    pub images: Vec<PlotImageFile>,
}

/// A date's 3D view.
#[derive(Debug, Clone, Serialize)]
pub struct View3dFile {
    pub date: String,
    pub png: PathBuf,
    pub points_drawn: usize,
}

/// What [`write_plot_report`] wrote.
#[derive(Debug, Clone, Serialize)]
pub struct PlotReport {
    pub plot_id: String,
    pub point_in_world: DVec3,
    pub datasets: Vec<DatasetImages>,
    pub views3d: Vec<View3dFile>,
    pub grid_png: PathBuf,
}

fn order_of_first(items: impl Iterator<Item = String>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for item in items {
        if !out.contains(&item) {
            out.push(item);
        }
    }
    out
}

/// Writes the pictures of plot `plot` (layout index) around `point` into `out_dir`; the 3D views
/// need `ctx` (None leaves them out). `stats` are in `datasets` order.
#[allow(clippy::too_many_arguments)]
pub fn write_plot_report(
    datasets: &[PlotDataset],
    stats: &[DatasetStats],
    layout: &Layout,
    plot: usize,
    point: DVec3,
    ctx: Option<&GpuContext>,
    options: &PlotReportOptions,
    out_dir: &Path,
    progress: &mut dyn FnMut(&str),
) -> Result<PlotReport> {
    let the_plot = &layout.plots[plot];
    let ground_of =
        |d: usize| stats.get(d).and_then(|s| s.plots.get(plot)).and_then(|s| s.ground_z_m).unwrap_or(point.z);
    let mut per_dataset = Vec::new();
    let mut crops = Vec::new();
    for (d, dataset) in datasets.iter().enumerate() {
        progress(&format!("images of {}", dataset.name));
        // One catalogue per dataset: a date's images come from that date's dataset only.
        let catalog = ImageCatalog::from_project(&dataset.project, &dataset.trajectory)?;
        let bp = BackprojectOptions { max_range_m: options.max_range_m, ..Default::default() };
        let result = backproject_in(&catalog, point, &bp)?;
        let ring: Vec<DVec3> = the_plot.ring_m.iter().map(|p| p.extend(ground_of(d))).collect();
        let mut images = Vec::new();
        let mut crop = None;
        for (k, hit) in result.hits.iter().take(options.images_per_dataset).enumerate() {
            let title = format!(
                "plot {}  {} {}  {}/{}  {:.1} m",
                the_plot.id, dataset.date, dataset.platform, hit.camera, hit.image, hit.distance_m
            );
            let (mut image, info) = plot_image(&catalog, hit, &ring)?;
            if k == 0 {
                crop = Some(plot_crop(&image, &info, CELL_SIZE_PX));
            }
            caption(&mut image, &title)?;
            let png = out_dir
                .join("images")
                .join(&dataset.name)
                .join(format!("{k:02}_{}", snapshot_name(&hit.camera, &hit.image)));
            save_plot_png(&png, &image)?;
            let source = catalog.image_path(hit.image_index).unwrap_or_default();
            images.push(PlotImageFile { png, source, info });
        }
        crops.push(crop);
        per_dataset.push(DatasetImages {
            dataset: dataset.name.clone(),
            date: dataset.date.clone(),
            platform: dataset.platform.clone(),
            images_seeing_point: result.hits.len(),
            images,
        });
    }
    let dates = order_of_first({
        let mut d: Vec<String> = datasets.iter().map(|d| d.date.clone()).collect();
        d.sort();
        d.into_iter()
    });
    let platforms = order_of_first(datasets.iter().map(|d| d.platform.clone()));
    let mut views3d = Vec::new();
    if let Some(ctx) = ctx {
        for date in &dates {
            progress(&format!("3D view of {date}"));
            let members: Vec<usize> = (0..datasets.len()).filter(|&d| &datasets[d].date == date).collect();
            let files: Vec<PathBuf> = members.iter().flat_map(|&d| datasets[d].lidar_files()).collect();
            let ground_z = members.iter().map(|&d| ground_of(d)).sum::<f64>() / members.len().max(1) as f64;
            let centre = the_plot.ring_m.iter().copied().sum::<glam::DVec2>() / the_plot.ring_m.len() as f64;
            let origin = centre.extend(ground_z);
            let points = points_near_plot(&files, &the_plot.ring_m, origin)?;
            let ring: Vec<Vec3> = the_plot.ring_m.iter().map(|p| (p.extend(ground_z) - origin).as_vec3()).collect();
            let caption = format!("plot {} on {date}: {} LiDAR points (all platforms)", the_plot.id, points.len());
            let image = render_plot_view(ctx, &points, &ring, &caption)?;
            let png = out_dir.join(format!("view3d_{}.png", snapshot_name(date, "").trim_end_matches("_.png")));
            save_plot_png(&png, &image)?;
            views3d.push(View3dFile { date: date.clone(), png, points_drawn: points.len() });
        }
    }
    let cells: Vec<Vec<GridCell>> = dates
        .iter()
        .map(|date| {
            platforms
                .iter()
                .map(|platform| {
                    let d = datasets.iter().position(|x| &x.date == date && &x.platform == platform);
                    let picture = d.and_then(|d| crops[d].clone());
                    let numbers = d.and_then(|d| stats.get(d)).and_then(|s| s.plots.get(plot));
                    let caption = match numbers {
                        None => vec!["no dataset".to_string()],
                        Some(s) => vec![
                            format!(
                                "p95 {}  p50 {}",
                                s.height_p95_m.map_or("-".into(), |v| format!("{v:.2} m")),
                                s.height_p50_m.map_or("-".into(), |v| format!("{v:.2} m"))
                            ),
                            format!(
                                "cover {}  {:.0} pts/m2",
                                s.canopy_cover.map_or("-".into(), |v| format!("{:.0} %", 100.0 * v)),
                                s.density_per_m2
                            ),
                        ],
                    };
                    GridCell { picture, caption }
                })
                .collect()
        })
        .collect();
    let title = format!("plot {}: rows = dates, columns = platforms (nearest image of each dataset)", the_plot.id);
    let grid = grid_picture(&title, &dates, &platforms, &cells, &font()?);
    let grid_png = out_dir.join("grid.png");
    save_plot_png(&grid_png, &grid)?;
    Ok(PlotReport { plot_id: the_plot.id.clone(), point_in_world: point, datasets: per_dataset, views3d, grid_png })
}
