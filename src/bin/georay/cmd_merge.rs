//! `georay merge PLAN.json --out OUT.laz` (the tiles into the single-process colorize output, byte
//! for byte) and `georay status PLAN.json` (done / pending tiles, predicted against measured).

use std::path::PathBuf;

use georay::shard::{merge_plan, plan_status, LoadedPlan};

/// Arguments of `georay merge`.
#[derive(clap::Args)]
pub struct MergeArgs {
    /// The plan whose tiles are all done.
    plan: PathBuf,
    /// The merged LAS/LAZ, written atomically.
    #[arg(long)]
    out: PathBuf,
    /// Also write a JSON index of the per-tile LAZ files (file, owned points, stations, box, SHA-256).
    #[arg(long)]
    tile_index: Option<PathBuf>,
    /// Print a JSON summary.
    #[arg(long)]
    json: bool,
}

/// Arguments of `georay status`.
#[derive(clap::Args)]
pub struct StatusArgs {
    /// The plan.
    plan: PathBuf,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

pub fn run_merge(args: MergeArgs) -> anyhow::Result<()> {
    let plan = LoadedPlan::read(&args.plan)?;
    georay::io::check_output(&args.out, &[&args.plan, &plan.plan.input, &plan.plan.project])?;
    let summary = merge_plan(&plan, &args.out, args.tile_index.as_deref())?;
    if args.json {
        return crate::emit(&serde_json::to_string_pretty(&summary)?);
    }
    crate::emit(&format!(
        "merged {} tiles: {} points ({} coloured, {}) -> {}",
        summary.tiles,
        summary.points,
        summary.points_colored,
        summary.backend,
        summary.output.display()
    ))
}

pub fn run_status(args: StatusArgs) -> anyhow::Result<()> {
    let plan = LoadedPlan::read(&args.plan)?;
    let status = plan_status(&plan);
    if args.json {
        return crate::emit(&serde_json::to_string_pretty(&status)?);
    }
    let mut lines = vec![format!(
        "{}: {} of {} tiles done, {} pending; {} of {} tasks done; predicted {:.1} CPU s vs measured {:.1} s for the done tiles",
        args.plan.display(),
        status.done,
        status.tiles.len(),
        status.pending,
        status.tasks_done,
        status.tasks,
        status.predicted_cpu_s_done,
        status.measured_s_done
    )];
    lines.push("tile  task  state    points  images  predicted_s  measured_s  peak_MiB".into());
    for t in &status.tiles {
        let m = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.2}"));
        lines.push(format!(
            "{:>4}  {:>4}  {:<7}  {:>6}  {:>6}  {:>11.2}  {:>10}  {:>8}",
            t.tile,
            t.task,
            if t.done { "done" } else { "pending" },
            t.points,
            t.images,
            t.predicted_cpu_s,
            m(t.measured_s),
            m(t.peak_rss_mib)
        ));
    }
    crate::emit(&lines.join("\n"))
}
