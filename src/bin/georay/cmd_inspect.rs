//! `georay inspect FILE...`: a readable or JSON summary of each file.

use std::path::PathBuf;

use anyhow::Context;

/// Arguments of `georay inspect`.
#[derive(clap::Args)]
pub struct Args {
    /// Files to summarise (format chosen by extension and content).
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Print JSON (an array when several files are given).
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let mut summaries = Vec::new();
    for path in &args.files {
        let summary = georay::inspect::inspect(path).with_context(|| format!("cannot inspect {}", path.display()))?;
        if !args.json {
            crate::emit(&summary.to_text())?;
        }
        summaries.push(summary);
    }
    if args.json {
        let out = if summaries.len() == 1 {
            serde_json::to_string_pretty(&summaries[0])?
        } else {
            serde_json::to_string_pretty(&summaries)?
        };
        crate::emit(&out)?;
    }
    Ok(())
}
