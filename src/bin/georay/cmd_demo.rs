//! `georay demo`: simulate a small corridor, then run every capability on it and index the results.

use std::path::PathBuf;
use std::time::Instant;

use georay::gpu::GpuContext;
use georay::io::write_atomically;
use georay::sim::{generate, SimConfig};
use georay::Backend;
use serde::Serialize;

use crate::demo_steps::{self, ColorizeStep, IcpStep, OverlayStep, QcStep, ReportStep};
use crate::device::Device;

/// Arguments of `georay demo`.
#[derive(clap::Args)]
pub struct Args {
    /// Output folder.
    #[arg(long, default_value = "demo_out")]
    out: PathBuf,
    /// Compute backend for the kernels.
    #[arg(long, value_enum, default_value = "auto")]
    backend: Backend,
    /// Print the index as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct DemoIndex {
    dataset: PathBuf,
    project: PathBuf,
    backend: String,
    simulation_s: f64,
    lidar_points: u64,
    images: u64,
    overlay: OverlayStep,
    registration: IcpStep,
    calibration_qc: QcStep,
    colorize: ColorizeStep,
    report: ReportStep,
    /// wgpu devices this process created (at most one: every step shares it).
    devices_created: usize,
    total_s: f64,
}

pub fn run(args: Args, device: &Device) -> anyhow::Result<()> {
    let start = Instant::now();
    let bar = crate::progress::spinner(!args.json);
    let dataset = args.out.join("dataset");
    let summary = generate(&SimConfig::default(), &dataset, &mut |m| bar.set_message(format!("simulating: {m}")))?;
    let simulation_s = start.elapsed().as_secs_f64();
    let resolved = device.resolve(args.backend)?;
    let backend = resolved.describe();
    bar.set_message("projecting LiDAR points into an image");
    let overlay = demo_steps::overlay(&summary.project, &args.out, resolved.kernel_device())?;
    bar.set_message("registering two consecutive scans (multi-scale ICP)");
    let registration = demo_steps::icp(&dataset, resolved)?;
    bar.set_message("calibration QC against the simulator's truth");
    let calibration_qc = demo_steps::qc(&summary.project, &args.out)?;
    bar.set_message("colourising the LiDAR from the images (occlusion-tested)");
    let colorize = demo_steps::colorize(&summary.project, &args.out, resolved, device)?;
    bar.set_message("writing the QC report (HTML + PNG + JSON)");
    let report = demo_steps::report(&summary.project, &colorize.output, &args.out, device)?;
    bar.finish_and_clear();
    let index = DemoIndex {
        dataset,
        project: summary.project.clone(),
        backend,
        simulation_s,
        lidar_points: summary.lidar_points,
        images: summary.images,
        overlay,
        registration,
        calibration_qc,
        colorize,
        report,
        devices_created: GpuContext::devices_created(),
        total_s: start.elapsed().as_secs_f64(),
    };
    let index_path = args.out.join("index.json");
    let text = serde_json::to_string_pretty(&index)?;
    write_atomically(&index_path, |f| {
        std::io::Write::write_all(f, text.as_bytes()).map_err(|e| georay::Error::io(&index_path, e))
    })?;
    if args.json {
        crate::emit(&text)?;
    } else {
        let (o, r, q, c) = (&index.overlay, &index.registration, &index.calibration_qc, &index.colorize);
        crate::emit(&format!(
            "georay demo: {} LiDAR points, {} images simulated in {:.1} s ({} backend)\n  \
             project      {}\n  \
             overlay      {} ({} points drawn)\n  \
             registration scans 40->41: {:.3} m / {:.3} deg from truth (step {:.2} m, fitness {:.2})\n  \
             QC           {} check observations, mean {:.2} px, max {:.2} px: {}\n  \
             colorize     {} of {} points coloured from {} images: {}\n  \
             picture      {}\n  \
             report       {} ({} figures, QC verdict {})\n  \
             index        {} (total {:.1} s)",
            index.lidar_points,
            index.images,
            index.simulation_s,
            index.backend,
            index.project.display(),
            o.png.display(),
            o.points_drawn,
            r.error_m,
            r.error_deg,
            r.true_step_m,
            r.fitness,
            q.observations,
            q.mean_error_px,
            q.max_error_px,
            q.report.display(),
            c.summary.points_colored,
            c.summary.points_in,
            c.summary.images_used,
            c.output.display(),
            c.view.as_ref().map_or_else(
                || format!("skipped ({})", c.view_skipped.as_deref().unwrap_or("?")),
                |v| v.png.display().to_string()
            ),
            index.report.index_html.display(),
            index.report.figures,
            index.report.qc_verdict,
            index_path.display(),
            index.total_s
        ))?;
    }
    Ok(())
}
