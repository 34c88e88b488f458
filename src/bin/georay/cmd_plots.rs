//! `georay plots PROJECT.toml... --layout LAYOUT (--point X,Y,Z | --plot ID) --out DIR`: plot
//! statistics of every plot for every dataset, and the selected plot in images, 3D and a grid.

use std::path::PathBuf;

use glam::DVec3;

use georay::apps::plots::datasets::load_datasets;
use georay::apps::plots::layout::{Layout, LayoutCrs};
use georay::apps::plots::selection::{resolve, Selection};
use georay::apps::plots::stats::{plot_stats, PlotStatsOptions};
use georay::apps::plots::stats_output::{write_stats, DatasetStats};
use georay::report::plots_report::{write_plot_report, PlotReport, PlotReportOptions};

use crate::exit_code::{Exit, NOTHING_PRODUCED, USAGE};

/// The frame of a layout's coordinates when no EPSG code is given.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum LayoutFrame {
    /// WGS84 longitude, latitude in degrees (the GeoJSON default, RFC 7946).
    Wgs84,
    /// The datasets' mapping frame (x, y metres).
    Mapping,
}

/// Arguments of `georay plots`.
#[derive(clap::Args)]
pub struct Args {
    /// Project files, one per date and platform, all in one mapping frame.
    #[arg(required = true)]
    projects: Vec<PathBuf>,
    /// Plot layout: GeoJSON FeatureCollection of Polygons with a `plot_id` property, or a corners
    /// CSV (`plot_id,x1,y1,x2,y2,x3,y3,x4,y4`).
    #[arg(long)]
    layout: PathBuf,
    /// The layout's coordinates are in this EPSG CRS (e.g. 32632 for UTM 32N), converted with
    /// proj4rs into the projects' mapping frame.
    #[arg(long)]
    layout_epsg: Option<u16>,
    /// The layout's coordinates are WGS84 lon/lat (GeoJSON's default) or already in the mapping
    /// frame. A corners CSV needs this or --layout-epsg.
    #[arg(long, value_enum)]
    layout_frame: Option<LayoutFrame>,
    /// Select the plot holding this point (mapping frame, metres): X,Y,Z.
    #[arg(long, value_parser = crate::cmd_backproject::parse_point, allow_hyphen_values = true,
          required_unless_present = "plot", conflicts_with = "plot")]
    point: Option<DVec3>,
    /// Select the plot with this plot_id (its centre on the ground is the point).
    #[arg(long)]
    plot: Option<String>,
    /// Output folder: stats.csv, stats.json (every plot, every dataset), images/<dataset>/,
    /// view3d_<date>.png, grid.png, plot.json.
    #[arg(long)]
    out: PathBuf,
    /// Images per dataset (nearest first).
    #[arg(long, default_value_t = 3)]
    images: usize,
    /// Only images whose centre is within this distance of the point, metres.
    #[arg(long, default_value_t = 60.0)]
    max_range_m: f64,
    /// Points at least this high above the ground model are canopy, metres.
    #[arg(long, default_value_t = 0.05)]
    canopy_min_height_m: f64,
    /// Ground model cell (lowest point per cell), metres.
    #[arg(long, default_value_t = 1.0)]
    ground_cell_m: f64,
    /// Leave out the 3D views (they need a GPU adapter; lavapipe will do).
    #[arg(long)]
    no_3d: bool,
    /// Print plot.json's content.
    #[arg(long)]
    json: bool,
}

fn usage(message: String) -> anyhow::Error {
    anyhow::Error::new(Exit { code: USAGE, message })
}

fn layout_crs(args: &Args) -> anyhow::Result<LayoutCrs> {
    let is_csv = args.layout.extension().is_some_and(|e| e.eq_ignore_ascii_case("csv"));
    Ok(match (args.layout_epsg, args.layout_frame) {
        (Some(_), Some(_)) => return Err(usage("give --layout-epsg or --layout-frame, not both".into())),
        (Some(4326), None) => LayoutCrs::Wgs84,
        (Some(code), None) => LayoutCrs::Epsg(code),
        (None, Some(LayoutFrame::Wgs84)) => LayoutCrs::Wgs84,
        (None, Some(LayoutFrame::Mapping)) => LayoutCrs::Mapping,
        (None, None) if is_csv => {
            return Err(anyhow::Error::new(Exit {
                code: crate::exit_code::BAD_INPUT,
                message: format!(
                    "{}: a corners CSV says nothing of its CRS: give --layout-epsg CODE, --layout-frame wgs84 or \
                     --layout-frame mapping",
                    args.layout.display()
                ),
            }))
        }
        (None, None) => LayoutCrs::Wgs84,
    })
}

pub fn run(args: Args, device: &crate::device::Device) -> anyhow::Result<()> {
    let positive = |v: f64| v.is_finite() && v > 0.0;
    if args.images == 0
        || !positive(args.max_range_m)
        || !positive(args.ground_cell_m)
        || !args.canopy_min_height_m.is_finite()
    {
        return Err(usage("--images, --max-range-m and --ground-cell-m must be positive".into()));
    }
    let crs = layout_crs(&args)?;
    georay::io::check_output_dir(&args.out)?;
    let bar = crate::progress::spinner(!args.json);
    let (datasets, frame) = load_datasets(&args.projects)?;
    let layout = Layout::load(&args.layout, crs, frame)?;
    let selection = match (&args.point, &args.plot) {
        (Some(p), _) => Selection::Point(*p),
        (None, Some(id)) => Selection::Plot(id.clone()),
        (None, None) => return Err(usage("give --point X,Y,Z or --plot ID".into())),
    };
    if let Selection::Point(_) = selection {
        // A point outside every plot is refused before any statistics are computed.
        resolve(&layout, &selection, |_| None)?;
    }
    let options = PlotStatsOptions {
        ground_cell_m: args.ground_cell_m,
        canopy_min_height_m: args.canopy_min_height_m,
        ..Default::default()
    };
    let mut stats = Vec::with_capacity(datasets.len());
    for d in &datasets {
        bar.set_message(format!("statistics of {}", d.name));
        let plots = plot_stats(&layout, &d.lidar_files(), &options)?;
        stats.push(DatasetStats { dataset: d.name.clone(), date: d.date.clone(), platform: d.platform.clone(), plots });
    }
    let points: u64 = stats.iter().flat_map(|s| &s.plots).map(|p| p.points).sum();
    if points == 0 {
        return Err(anyhow::Error::new(Exit {
            code: NOTHING_PRODUCED,
            message: format!(
                "no LiDAR point of the {} datasets falls in any of the {} plots of {}: is the layout in the datasets' \
                 place and CRS?",
                datasets.len(),
                layout.plots.len(),
                args.layout.display()
            ),
        }));
    }
    let ground_z = |plot: usize| {
        let values: Vec<f64> = stats.iter().filter_map(|s| s.plots.get(plot).and_then(|p| p.ground_z_m)).collect();
        (!values.is_empty()).then(|| values.iter().sum::<f64>() / values.len() as f64)
    };
    let (plot, point) = resolve(&layout, &selection, ground_z)?;
    write_stats(&args.out, &stats)?;
    let ctx = if args.no_3d { None } else { Some(device.get()?) };
    let report_options = PlotReportOptions { images_per_dataset: args.images, max_range_m: args.max_range_m };
    let report =
        write_plot_report(&datasets, &stats, &layout, plot, point, ctx, &report_options, &args.out, &mut |m| {
            bar.set_message(m.to_string())
        })?;
    let text = serde_json::to_string_pretty(&report)?;
    georay::io::write_bytes_atomically(&args.out.join("plot.json"), text.as_bytes())?;
    bar.finish_and_clear();
    if args.json {
        return crate::emit(&text);
    }
    print_summary(&report, &stats, plot, &args)
}

fn print_summary(report: &PlotReport, stats: &[DatasetStats], plot: usize, args: &Args) -> anyhow::Result<()> {
    let p = report.point_in_world;
    crate::emit(&format!("plot {} holds ({:.3}, {:.3}, {:.3})", report.plot_id, p.x, p.y, p.z))?;
    for (d, s) in report.datasets.iter().zip(stats) {
        let n = &s.plots[plot];
        let fmt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.2} m"));
        crate::emit(&format!(
            "  {} {:>8}: {} images see it; p95 {} p50 {}, cover {}, {} points",
            d.date,
            d.platform,
            d.images_seeing_point,
            fmt(n.height_p95_m),
            fmt(n.height_p50_m),
            n.canopy_cover.map_or("-".to_string(), |c| format!("{:.0} %", 100.0 * c)),
            n.points
        ))?;
    }
    let plots = stats.first().map_or(0, |s| s.plots.len());
    crate::emit(&format!(
        "statistics of {plots} plots x {} datasets: {}",
        stats.len(),
        args.out.join("stats.csv").display()
    ))?;
    crate::emit(&format!("grid: {}", report.grid_png.display()))
}
