//! `georay colorize`: give every LiDAR point the colour of the image(s) that truly see it.

use std::path::PathBuf;

use anyhow::Context;
use georay::fusion::colorize::{colorize_file, ColorizeOptions};
use georay::fusion::colorize_blend::ColorPolicy;
use georay::project::Project;
use georay::Backend;

/// Arguments of `georay colorize`.
#[derive(clap::Args)]
pub struct Args {
    /// Project file (trajectory, cameras with calibration and images, LiDARs).
    project: PathBuf,
    /// Output LAS/LAZ (by extension); written atomically. An existing file is replaced (never an input).
    #[arg(long)]
    out: PathBuf,
    /// Input point cloud; default: the project's first LiDAR file.
    #[arg(long)]
    input: Option<PathBuf>,
    /// Which image gives a point its colour.
    #[arg(long, value_enum, default_value = "nearest-distance")]
    policy: ColorPolicy,
    /// Kernel backend for projection, depth splatting and visibility sampling.
    #[arg(long, value_enum, default_value = "auto")]
    backend: Backend,
    /// Points per streamed chunk (memory is bounded by about three chunks plus the images in use).
    #[arg(long, default_value_t = 1 << 20)]
    chunk_points: usize,
    /// Images within this many seconds of a point may colour it.
    #[arg(long, default_value_t = 4.0)]
    time_window_s: f64,
    /// Each image's depth map holds every point scanned within this many seconds of it (occluders).
    #[arg(long, default_value_t = 2.0)]
    occluder_window_s: f64,
    /// Depth-map splat radius in pixels (closes gaps between sparse scan lines).
    #[arg(long, default_value_t = 3)]
    splat_radius_px: u32,
    /// Depth-test tolerance, range-independent part, metres.
    #[arg(long, default_value_t = georay::fusion::depth_map::DepthTolerance::default().absolute_m)]
    depth_tolerance_m: f64,
    /// Depth-test tolerance, fraction of the point's depth added.
    #[arg(long, default_value_t = georay::fusion::depth_map::DepthTolerance::default().relative)]
    depth_tolerance_relative: f64,
    /// Disable the occlusion test (naive projection; paints occluders through; for comparison).
    #[arg(long)]
    no_depth_test: bool,
    /// Normalise each image to the same mean luminance before sampling.
    #[arg(long)]
    normalize_exposure: bool,
    /// Print a JSON summary.
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args, device: &crate::device::Device) -> anyhow::Result<()> {
    let project = Project::load(&args.project)?;
    let input = match &args.input {
        Some(p) => p.clone(),
        None => project
            .lidars
            .first()
            .and_then(|l| l.paths.first())
            .cloned()
            .with_context(|| format!("{}: no LiDAR file in the project; pass --input", args.project.display()))?,
    };
    georay::io::check_output(&args.out, &[&args.project, &input])?;
    let options = ColorizeOptions {
        policy: args.policy,
        chunk_points: args.chunk_points,
        time_window_s: args.time_window_s,
        occluder_window_s: args.occluder_window_s,
        splat_radius_px: args.splat_radius_px,
        depth_tolerance: georay::fusion::depth_map::DepthTolerance {
            absolute_m: args.depth_tolerance_m,
            relative: args.depth_tolerance_relative,
        },
        depth_test: !args.no_depth_test,
        normalize_exposure: args.normalize_exposure,
    };
    let backend = device.resolve(args.backend)?;
    let bar = crate::progress::bar(!args.json);
    let summary = colorize_file(&project, &input, &args.out, &options, backend, &mut |done, total| {
        bar.set_length(total);
        bar.set_position(done);
    })?;
    bar.finish_and_clear();
    if args.json {
        crate::emit(&serde_json::to_string_pretty(&summary)?)?;
    } else {
        crate::emit(&format!(
            "coloured {} of {} points ({} uncoloured) from {} images in {:.1} s ({:.0} points/s) -> {}",
            summary.points_colored,
            summary.points_in,
            summary.points_uncolored,
            summary.images_used,
            summary.elapsed_s,
            summary.points_per_s,
            args.out.display()
        ))?;
    }
    Ok(())
}
