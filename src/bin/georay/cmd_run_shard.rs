//! `georay run-shard PLAN.json [--index I]`: colorize one task's tiles (the index from --index,
//! JOB_COMPLETION_INDEX or SLURM_ARRAY_TASK_ID, through the resolver `georay render` uses).

use std::path::PathBuf;

use anyhow::Context;
use georay::project::shard_index::resolve_shard;
use georay::shard::{run_shard_with_views, LoadedPlan};
use georay::Backend;

use crate::device::Device;

/// Arguments of `georay run-shard`.
#[derive(clap::Args)]
pub struct Args {
    /// The plan written by `georay plan`.
    plan: PathBuf,
    /// Task index (0-based); default JOB_COMPLETION_INDEX (Kubernetes), else SLURM_ARRAY_TASK_ID.
    #[arg(long, conflicts_with = "all")]
    index: Option<u32>,
    /// Run every task here, one after the other (one machine).
    #[arg(long)]
    all: bool,
    /// Kernel backend (every tile of a plan must run on the same one to merge byte-identically).
    #[arg(long, value_enum, default_value = "auto")]
    backend: Backend,
    /// Print a JSON summary.
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args, device: &Device) -> anyhow::Result<()> {
    let plan = LoadedPlan::read(&args.plan)?;
    let count = plan.plan.tasks.len() as u32;
    let tasks: Vec<u32> = if args.all {
        (0..count).collect()
    } else {
        let shard = resolve_shard(args.index, Some(count), &|k| std::env::var(k).ok()).with_context(|| {
            format!("{}: {count} tasks (0..={}); pass --index I or --all", args.plan.display(), count.saturating_sub(1))
        })?;
        vec![shard.index]
    };
    let backend = device.resolve_compute(args.backend)?;
    // Views (`georay plan --views`) are drawn by the headless renderer: a wgpu adapter is needed.
    let gpu = match plan.plan.views {
        Some(_) => Some(device.get()?),
        None => None,
    };
    let bar = crate::progress::bar(!args.json);
    let mut summaries = Vec::new();
    for task in tasks {
        summaries.push(run_shard_with_views(&plan, task, backend, gpu, &mut |done, total| {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
        })?);
    }
    bar.finish_and_clear();
    if args.json {
        return crate::emit(&serde_json::to_string_pretty(&summaries)?);
    }
    for s in &summaries {
        crate::emit(&format!(
            "task {}/{}: tiles {:?}: {} colorized, {} already done, {:.1} s -> {}",
            s.task,
            s.tasks,
            s.tiles,
            s.colorized.len(),
            s.skipped_done.len(),
            s.elapsed_s,
            plan.tiles_dir().display()
        ))?;
    }
    Ok(())
}
