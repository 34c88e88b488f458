//! `georay report PROJECT.toml... --out DIR`: the self-contained QC report folder (index.html,
//! figures/*.png, report.json) over one or more projects.

use std::path::PathBuf;

use georay::report::html_report::{write_report, ReportInputs, ReportOptions};

use crate::device::Device;

/// Arguments of `georay report`.
#[derive(clap::Args)]
pub struct Args {
    /// Project files (TOML), one section each.
    #[arg(required = true)]
    projects: Vec<PathBuf>,
    /// Output folder: index.html, report.json and figures/ (files of the same names are replaced).
    #[arg(long)]
    out: PathBuf,
    /// Check-point file with measured pixels for the calibration QC (default: check_points.json
    /// beside each project; else the simulator's ground_truth/; else no QC section numbers).
    #[arg(long)]
    check_points: Option<PathBuf>,
    /// A `georay colorize` output: coverage (fraction coloured, per-image use) and a picture.
    #[arg(long)]
    colorized: Option<PathBuf>,
    /// A `georay eval --json` output: its APE / RPE numbers.
    #[arg(long = "eval")]
    eval_json: Option<PathBuf>,
    /// Lane ROIs (`georay lanes extract`'s rois.json, or a hand-edited file) over the first
    /// project: a table and the ROIs drawn as `georay lanes show` draws them.
    #[arg(long)]
    rois: Option<PathBuf>,
    /// Plot layout (GeoJSON of plot polygons, or a corners CSV with --layout-epsg): the projects
    /// are the trial's datasets (dates, platforms); statistics of every plot and one plot across
    /// dates.
    #[arg(long)]
    layout: Option<PathBuf>,
    /// EPSG code of the layout's coordinates (4326: WGS84 lon/lat, GeoJSON's default).
    #[arg(long, requires = "layout")]
    layout_epsg: Option<u16>,
    /// A `georay odometry` output folder: scans per status, rejection reasons, fitness and RMSE,
    /// the path and the motion per scan.
    #[arg(long)]
    odometry: Option<PathBuf>,
    /// Points drawn in a top view at most (the density map counts every point).
    #[arg(long, default_value_t = 2_000_000)]
    max_points_drawn: usize,
    /// Print a JSON summary (files written, QC verdict).
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args, device: &Device) -> anyhow::Result<()> {
    georay::io::check_output_dir(&args.out)?;
    let inputs = ReportInputs {
        projects: args.projects.clone(),
        check_points: args.check_points.clone(),
        colorized: args.colorized.clone(),
        eval_json: args.eval_json.clone(),
        rois: args.rois.clone(),
        odometry: args.odometry.clone(),
        layout: args.layout.clone(),
        layout_crs: args.layout_epsg.map(|code| match code {
            4326 => georay::apps::plots::layout::LayoutCrs::Wgs84,
            code => georay::apps::plots::layout::LayoutCrs::Epsg(code),
        }),
    };
    let options = ReportOptions { max_points_drawn: args.max_points_drawn.max(1) };
    let bar = crate::progress::spinner(!args.json);
    let ctx = device.get().map_err(|e| e.to_string());
    let (report, files) = write_report(ctx, &inputs, &options, &args.out, &mut |m| bar.set_message(m.to_string()))?;
    bar.finish_and_clear();
    let verdict = match report.qc_passed() {
        Some(true) => "pass",
        Some(false) => "fail",
        None => "none",
    };
    if args.json {
        let out = serde_json::json!({
            "index_html": files.index_html,
            "report_json": files.report_json,
            "figures": files.figures,
            "projects": report.projects.len(),
            "qc_verdict": verdict,
        });
        return crate::emit(&serde_json::to_string_pretty(&out)?);
    }
    crate::emit(&format!(
        "report: {} ({} figures, {} projects, QC verdict: {verdict})\n  data: {}",
        files.index_html.display(),
        files.figures,
        report.projects.len(),
        files.report_json.display()
    ))
}
