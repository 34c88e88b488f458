//! `georay lanes show`: ROI snapshots.

use std::path::PathBuf;

/// Arguments of `georay lanes show`.
#[derive(clap::Args)]
pub struct ShowArgs {
    /// Project file (TOML).
    project: PathBuf,
    /// ROI file (rois.json of `georay lanes extract`, or hand-edited).
    #[arg(long)]
    rois: PathBuf,
    /// Output folder (created).
    #[arg(long)]
    out: PathBuf,
}

pub fn run(_args: ShowArgs, _device: &crate::device::Device) -> anyhow::Result<()> {
    anyhow::bail!("lanes show: not built yet")
}
