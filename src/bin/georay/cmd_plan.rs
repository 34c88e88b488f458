//! `georay plan PROJECT.toml --tile-m 100 --out PLAN.json`: tiles along the trajectory for
//! colorization beyond one machine (then `run-shard` per task, `merge`).

use std::path::PathBuf;

use georay::fusion::colorize::ColorizeOptions;
use georay::fusion::colorize_blend::ColorPolicy;
use georay::shard::{make_plan, PlanOptions};

/// Arguments of `georay plan`.
#[derive(clap::Args)]
pub struct Args {
    /// Project file (trajectory, cameras, LiDAR).
    project: PathBuf,
    /// Tile length along the trajectory, metres (a tile owns the points scanned while the platform
    /// drove its stretch: every point belongs to exactly one tile).
    #[arg(long, default_value_t = 100.0)]
    tile_m: f64,
    /// Buffer each side, metres: read for occlusion and image choice, never written. The colorize
    /// time windows' worth of driving is always read as well (the answer depends on it).
    #[arg(long, default_value_t = 30.0)]
    buffer_m: f64,
    /// Number of tasks the tiles are balanced over (predicted cost); default one task per tile.
    #[arg(long)]
    tasks: Option<usize>,
    /// The plan (JSON), written atomically; tiles go to `<stem>.tiles/` beside it.
    #[arg(long)]
    out: PathBuf,
    /// LAS/LAZ to colorize (time-ordered, with GPS time); default the project's first LiDAR file.
    #[arg(long)]
    input: Option<PathBuf>,
    /// Colorize policy (as `georay colorize --policy`).
    #[arg(long, value_enum, default_value = "medoid")]
    policy: ColorPolicy,
    /// Points per streamed chunk (as `georay colorize --chunk-points`).
    #[arg(long, default_value_t = ColorizeOptions::default().chunk_points)]
    chunk_points: usize,
    /// As `georay colorize --time-window-s`.
    #[arg(long, default_value_t = ColorizeOptions::default().time_window_s)]
    time_window_s: f64,
    /// As `georay colorize --occluder-window-s`.
    #[arg(long, default_value_t = ColorizeOptions::default().occluder_window_s)]
    occluder_window_s: f64,
    /// A plan on paper: tiles from the trajectory and image timestamps only (e.g. `georay sim
    /// --trajectory-only`), points estimated at this scan rate; writes the cost model's totals
    /// (points, images, CPU-hours, GPU-hours by stage) instead of a runnable plan.
    #[arg(long)]
    estimate_points_per_s: Option<f64>,
    /// Render this job's views with the tiles (a `georay render` job file drawing this project):
    /// each view goes to the tile nearest its anchor (top tile centre, eye, image time), and
    /// run-shard renders it into `<stem>.tiles/views/` beside the tile, the bytes `georay render`
    /// writes. Needs a wgpu adapter where the tasks run.
    #[arg(long, conflicts_with = "estimate_points_per_s")]
    views: Option<PathBuf>,
    /// With --estimate-points-per-s: GPU seconds per coloured point, measured on a GPU (a sample
    /// tile's `elapsed_s / points_colored` in its done marker after `georay run-shard --backend
    /// gpu`). Without it the paper plan reports no GPU-hours (no speed-up is assumed), only the
    /// CPU-hours that stay on the CPUs whatever the GPU (LAZ and image decode).
    #[arg(long, requires = "estimate_points_per_s")]
    gpu_s_per_point: Option<f64>,
    /// Print the plan's summary as JSON.
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    georay::io::check_output(&args.out, &[&args.project])?;
    let options = PlanOptions {
        tile_m: args.tile_m,
        buffer_m: args.buffer_m,
        tasks: args.tasks,
        input: args.input,
        colorize: ColorizeOptions {
            policy: args.policy,
            chunk_points: args.chunk_points,
            time_window_s: args.time_window_s,
            occluder_window_s: args.occluder_window_s,
            ..ColorizeOptions::default()
        },
        views: args.views,
        ..PlanOptions::default()
    };
    if let Some(rate) = args.estimate_points_per_s {
        let paper = georay::shard::estimate_plan(&args.project, &options, rate, args.gpu_s_per_point, &args.out)?;
        if args.json {
            let mut value = serde_json::to_value(&paper)?;
            value.as_object_mut().map(|o| o.remove("tile_costs"));
            return crate::emit(&serde_json::to_string_pretty(&value)?);
        }
        return crate::emit(&format!(
            "on paper: {} tiles over {:.1} km, {} points ({:.2}x read), {} image decodes of {} images: {:.1} CPU-h (LAZ {:.1}, images {:.1}, colour {:.1}); with GPUs {} + {:.1} CPU-h (decode); merge {:.1} h -> {}",
            paper.tiles,
            paper.length_m / 1000.0,
            paper.totals.points,
            paper.read_factor,
            paper.totals.images,
            paper.images_distinct,
            paper.cpu_hours_total,
            paper.cpu_hours_laz_decode,
            paper.cpu_hours_image_decode,
            paper.cpu_hours_colorize,
            paper.gpu_hours.map_or("GPU-h not measured (--gpu-s-per-point)".to_string(), |g| format!("{g:.2} GPU-h")),
            paper.cpu_hours_with_gpu,
            paper.merge_hours,
            args.out.display()
        ));
    }
    let plan = make_plan(&args.project, &options, &args.out)?;
    let t = &plan.totals;
    if args.json {
        let summary = serde_json::json!({
            "plan": args.out, "tiles": plan.tiles.len(), "tasks": plan.tasks.len(), "length_m": plan.length_m,
            "points": plan.point_count, "totals": t,
        });
        return crate::emit(&serde_json::to_string_pretty(&summary)?);
    }
    crate::emit(&format!(
        "{} tiles of {} m over {:.0} m in {} tasks: {} points ({} read with buffers), {} image uses, {:.0} predicted CPU s -> {}\nrun: sbatch --array=0-{} deploy/slurm/georay_shard.sbatch {}",
        plan.tiles.len(),
        plan.tile_m,
        plan.length_m,
        plan.tasks.len(),
        t.points,
        t.points_read,
        t.images,
        t.predicted_cpu_s,
        args.out.display(),
        plan.tasks.len() - 1,
        args.out.display()
    ))
}
