//! `georay render JOB.toml --out DIR [--shard I/N]`: batch rendering of a job's views (resumable:
//! views already in DIR are skipped), this process's shard only.

use std::path::PathBuf;

use georay::project::shard_index::{parse_shard, resolve_shard};
use georay::render_jobs::{run_render_job, RenderJob};

use crate::device::Device;

/// Arguments of `georay render`.
#[derive(clap::Args)]
pub struct Args {
    /// Job file (TOML): the project and its [[views]].
    job: PathBuf,
    /// Output folder for the PNGs (views already there are skipped; others written atomically).
    #[arg(long)]
    out: PathBuf,
    /// This process's shard, `I/N` (0-based); same as --index I --count N.
    #[arg(long, conflicts_with_all = ["index"])]
    shard: Option<String>,
    /// Shard index (0-based); default JOB_COMPLETION_INDEX, else SLURM_ARRAY_TASK_ID.
    #[arg(long)]
    index: Option<u32>,
    /// Number of shards (default: SLURM_ARRAY_TASK_COUNT under Slurm, else 1).
    #[arg(long)]
    count: Option<u32>,
    /// Print a JSON summary.
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args, device: &Device) -> anyhow::Result<()> {
    georay::io::check_output_dir(&args.out)?;
    let (index, count) = match &args.shard {
        Some(text) => {
            let (i, n) = parse_shard(text)?;
            (Some(i), Some(n))
        }
        None => (args.index, args.count),
    };
    let shard = resolve_shard(index, count, &|k| std::env::var(k).ok())?;
    let job = RenderJob::read(&args.job)?;
    let ctx = device.get()?;
    let bar = crate::progress::bar(!args.json);
    let summary = run_render_job(ctx, &job, shard, &args.out, &mut |done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    })?;
    bar.finish_and_clear();
    if args.json {
        return crate::emit(&serde_json::to_string_pretty(&summary)?);
    }
    crate::emit(&format!(
        "shard {}/{}: {} of {} views are this shard's; {} rendered, {} already there ({} points drawn) in {}",
        summary.shard.index,
        summary.shard.count,
        summary.views_in_shard,
        summary.views_total,
        summary.rendered,
        summary.skipped_existing,
        summary.points_drawn,
        args.out.display()
    ))
}
