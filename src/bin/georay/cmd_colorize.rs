//! `georay colorize`: give every LiDAR point the colour of the image(s) that truly see it.

use std::path::PathBuf;

use anyhow::Context;
use georay::fusion::colorize::{colorize_file, ColorizeOptions, ColorizeSummary};

use crate::exit_code::{self, Exit};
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
    #[arg(long, value_enum, default_value = "medoid")]
    policy: ColorPolicy,
    /// Kernel backend for projection, depth splatting and visibility sampling.
    #[arg(long, value_enum, default_value = "auto")]
    backend: Backend,
    /// Points per streamed chunk (memory is bounded by about three chunks plus the images in use; the
    /// output does not depend on it).
    #[arg(long, default_value_t = ColorizeOptions::default().chunk_points)]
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
    /// Sloped splats: surfaces seen up to this angle from their normal (grazing road) do not hide
    /// themselves (the splat's depth grows by tan(angle) / focal length per pixel); 0 = flat.
    #[arg(long, default_value_t = ColorizeOptions::default().max_incidence_deg)]
    max_incidence_deg: f64,
    /// Depth-test tolerance, range-independent part, metres.
    #[arg(long, default_value_t = ColorizeOptions::default().depth_tolerance.absolute_m)]
    depth_tolerance_m: f64,
    /// Depth-test tolerance, fraction of the point's depth added.
    #[arg(long, default_value_t = ColorizeOptions::default().depth_tolerance.relative)]
    depth_tolerance_relative: f64,
    /// Disable the occlusion test (naive projection; paints occluders through; for comparison).
    #[arg(long)]
    no_depth_test: bool,
    /// Normalise each image to the same mean luminance before sampling.
    #[arg(long)]
    normalize_exposure: bool,
    /// Solve one exposure gain per image by least squares over the points several images see
    /// (median log-luminance difference per image pair, Huber-reweighted; each connected group of
    /// images keeps its geometric-mean brightness) and divide each image's colours by it. Reads the
    /// input twice (about twice the run time); the gains are in the --json summary (`exposure`).
    /// Default off; not with --normalize-exposure.
    #[arg(long, conflicts_with = "normalize_exposure")]
    solve_exposure: bool,
    /// Back-face test: a point whose surface normal (PCA of its neighbours within 0.15 m scanned
    /// within 1 s, oriented towards the scanner) faces away from a camera, n . v < -COS with v
    /// the unit vector to the camera, is not visible to it (far sides of poles, hidden side faces).
    #[arg(long, default_value_t = 0.0)]
    backface_min_cos: f64,
    /// Turn the back-face test off (the depth test alone decides).
    #[arg(long)]
    no_backface_test: bool,
    /// RGB (8-bit "R,G,B") of the points no image colours when the input has no RGB; where it has
    /// one, it is kept. Their image_id is 4294967295 (none) either way.
    #[arg(long, default_value = "0,0,0", value_parser = parse_rgb8)]
    uncolored_rgb: [u8; 3],
    /// Exit 4 (nothing usable) when fewer than this fraction of the points are coloured (the
    /// output is still written, for inspection); a run that colours no point at all exits 4 anyway.
    #[arg(long, default_value_t = 0.0)]
    min_colored_fraction: f64,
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
    if !(0.0..=1.0).contains(&args.min_colored_fraction) {
        return Err(georay::Error::InvalidInput(format!(
            "--min-colored-fraction must be within 0..=1, got {}",
            args.min_colored_fraction
        ))
        .into());
    }
    let options = ColorizeOptions {
        policy: args.policy,
        chunk_points: args.chunk_points,
        time_window_s: args.time_window_s,
        occluder_window_s: args.occluder_window_s,
        splat_radius_px: args.splat_radius_px,
        max_incidence_deg: args.max_incidence_deg,
        depth_tolerance: georay::fusion::depth_map::DepthTolerance {
            absolute_m: args.depth_tolerance_m,
            relative: args.depth_tolerance_relative,
        },
        depth_test: !args.no_depth_test,
        normalize_exposure: args.normalize_exposure,
        solve_exposure: args.solve_exposure,
        backface_min_cos: (!args.no_backface_test).then_some(args.backface_min_cos),
        uncolored_rgb: args.uncolored_rgb,
    };
    let backend = device.resolve_compute(args.backend)?;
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
    check_colored(&summary, args.min_colored_fraction)
}

/// Warn with the diagnosis when few points were coloured; exit 4 when none were, or fewer than
/// `min_fraction`.
fn check_colored(summary: &ColorizeSummary, min_fraction: f64) -> anyhow::Result<()> {
    let fraction = summary.colored_fraction();
    let causes = summary.diagnosis.as_ref().map(|d| d.causes.join("; ")).unwrap_or_default();
    let why = if causes.is_empty() {
        "no cause found in the frames or times: check the calibration, masks and depth tolerance".to_string()
    } else {
        causes
    };
    // With no point coloured the error below carries the diagnosis.
    if summary.diagnosis.is_some() && summary.points_colored > 0 {
        tracing::warn!(
            colored = summary.points_colored,
            points = summary.points_in,
            "only {:.1} % of the points were coloured: {why}",
            100.0 * fraction
        );
    }
    let nothing_usable = |message: String| Exit { code: exit_code::NOTHING_PRODUCED, message };
    if summary.points_colored == 0 {
        return Err(nothing_usable(format!("no point of {} was coloured: {why}", summary.points_in)).into());
    }
    if fraction < min_fraction {
        return Err(nothing_usable(format!(
            "{:.1} % of the points coloured, below --min-colored-fraction {min_fraction}: {why}",
            100.0 * fraction
        ))
        .into());
    }
    Ok(())
}

/// "R,G,B" with each 0..=255.
fn parse_rgb8(s: &str) -> Result<[u8; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let bad = || format!("expected R,G,B with each 0..=255, got {s:?}");
    let [r, g, b] = parts.as_slice() else { return Err(bad()) };
    let c = |v: &str| v.parse::<u8>().map_err(|_| bad());
    Ok([c(r)?, c(g)?, c(b)?])
}
