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
