//! Which implementation of a kernel runs: the WGSL kernel, its CPU twin, or the best available.

use serde::{Deserialize, Serialize};

/// Compute backend selection, carried by every options struct and `--backend` on the CLI.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Backend {
    /// The WGSL kernel on a wgpu device (fails when no adapter exists).
    Gpu,
    /// The rayon CPU twin.
    Cpu,
    /// The GPU when a real (non-CPU) adapter exists, else the CPU twin: on a 2-core machine
    /// lavapipe is slower than the rayon code.
    #[default]
    Auto,
}
