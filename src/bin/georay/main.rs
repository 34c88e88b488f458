//! The `georay` command line: inspect files, report the GPU, run the synthetic demo.

mod cmd_backproject;
mod cmd_colorize;
mod cmd_demo;
mod cmd_eval;
mod cmd_gpu_info;
mod cmd_inspect;
mod cmd_intersect;
mod cmd_lanes;
mod cmd_lanes_show;
mod cmd_merge;
mod cmd_objects;
mod cmd_objects_model;
mod cmd_odometry;
mod cmd_plan;
mod cmd_plots;
mod cmd_qc;
mod cmd_register;
mod cmd_render;
mod cmd_report;
mod cmd_run_shard;
mod cmd_sim;
mod cmd_sim_sequence;
mod demo_steps;
mod device;
mod exit_code;
mod interrupt;
mod progress;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Fuse LiDAR point clouds, camera images and GNSS/INS trajectories from mobile mapping systems.
#[derive(Parser)]
#[command(name = "georay", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate a small corridor, then run every capability on it (start here).
    Demo(cmd_demo::Args),
    /// Write a synthetic mobile-mapping dataset (corridor or plots) with exact ground truth.
    Sim(cmd_sim::Args),
    /// Colour LiDAR points from the project's images, with occlusion (depth-map) testing.
    Colorize(cmd_colorize::Args),
    /// Register two point clouds (multi-scale ICP) and print target_from_source.
    Register(cmd_register::Args),
    /// Every image that sees a 3D point, nearest first, with pixels (and a marked snapshot).
    Backproject(cmd_backproject::Args),
    /// Least-squares intersection of pixel measurements in two or more images.
    Intersect(cmd_intersect::Args),
    /// Plot trials: statistics of every plot per dataset (stats.csv/json), the selected plot in
    /// every date's and platform's images, in 3D and in a growth grid.
    Plots(cmd_plots::Args),
    /// Lane-width QC: markings from LiDAR intensity, widths, ROIs, ROI snapshots.
    Lanes(cmd_lanes::Args),
    /// Objects from 2D detections and the synchronised LiDAR: 3D positions and the merged map.
    Objects(cmd_objects::Args),
    /// Calibration QC against a truth: report.json and a PNG per camera.
    Qc(cmd_qc::Args),
    /// Batch rendering of a job file's views (tiles, perspectives, fly-through, overlays), sharded.
    Render(cmd_render::Args),
    /// Plan a corridor's colorization as tiles for many machines (Slurm array, Kubernetes Indexed Job).
    Plan(cmd_plan::Args),
    /// Colorize one task of a plan (index from --index, JOB_COMPLETION_INDEX or SLURM_ARRAY_TASK_ID).
    RunShard(cmd_run_shard::Args),
    /// Merge a plan's tiles into the single-process colorize output, byte for byte.
    Merge(cmd_merge::MergeArgs),
    /// A plan's done and pending tiles, predicted against measured cost.
    Status(cmd_merge::StatusArgs),
    /// The QC report folder (index.html + PNGs + report.json) of one or more projects.
    Report(cmd_report::Args),
    /// Summarise any supported file: LAS/LAZ, PLY, PCD, KITTI .bin, SBET, TUM/KITTI/EuRoC
    /// trajectories, KITTI calib, images, EXR, project TOML.
    Inspect(cmd_inspect::Args),
    /// LiDAR(-inertial) odometry of a KITTI-style sequence: trajectory, merged map, per-scan log.
    Odometry(cmd_odometry::Args),
    /// Trajectory evaluation against ground truth: ATE, RPE, KITTI drift (evo-compatible).
    Eval(cmd_eval::Args),
    /// Report the GPU adapter georay would use, its limits, and which backend `auto` picks.
    GpuInfo(cmd_gpu_info::Args),
}

/// Print a line on stdout; a closed pipe (`georay inspect f | head`) ends output quietly instead
/// of panicking as `println!` does.
pub fn emit(text: &str) -> anyhow::Result<()> {
    use std::io::Write;
    match writeln!(std::io::stdout().lock(), "{text}") {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        other => Ok(other?),
    }
}

fn main() -> ExitCode {
    // Mesa's device-select Vulkan layer asks a Wayland display to order the GPUs and, on a headless
    // machine without XDG_RUNTIME_DIR, prints "error: XDG_RUNTIME_DIR is invalid" on every adapter
    // probe (even `--backend auto` on the CPU). georay picks its adapter itself, so the layer is
    // turned off there. Set before any thread exists.
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() && std::env::var_os("NODEVICE_SELECT").is_none() {
        std::env::set_var("NODEVICE_SELECT", "1");
    }
    tracing_subscriber::fmt()
        // Warnings (skipped images, repeated timestamps...) show unless RUST_LOG says otherwise.
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("warn")),
        )
        .with_writer(std::io::stderr)
        // Colour codes only on a terminal: a log file or a pipe gets plain text.
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .init();
    let cli = Cli::parse();
    if let Err(e) = interrupt::install() {
        eprintln!("error: cannot watch for SIGINT/SIGTERM: {e:#}");
        return ExitCode::from(exit_code::FAILURE);
    }
    // The process's one device, opened by the first command step that needs it.
    let device = device::Device::default();
    let result = match cli.command {
        Command::Demo(args) => cmd_demo::run(args, &device),
        Command::Colorize(args) => cmd_colorize::run(args, &device),
        Command::Sim(args) => cmd_sim::run(args),
        Command::Inspect(args) => cmd_inspect::run(args),
        Command::GpuInfo(args) => cmd_gpu_info::run(args, &device),
        Command::Register(args) => cmd_register::run(args, &device),
        Command::Backproject(args) => cmd_backproject::run(args),
        Command::Intersect(args) => cmd_intersect::run(args, &device),
        Command::Qc(args) => cmd_qc::run(args),
        Command::Plots(args) => cmd_plots::run(args, &device),
        Command::Report(args) => cmd_report::run(args, &device),
        Command::Render(args) => cmd_render::run(args, &device),
        Command::Lanes(args) => cmd_lanes::run(args, &device),
        Command::Eval(args) => cmd_eval::run(args),
        Command::Plan(args) => cmd_plan::run(args),
        Command::RunShard(args) => cmd_run_shard::run(args, &device),
        Command::Merge(args) => cmd_merge::run_merge(args),
        Command::Status(args) => cmd_merge::run_status(args),
        Command::Objects(args) => cmd_objects::run(args, &device),
        Command::Odometry(args) => cmd_odometry::run(args),
    };
    match result {
        Ok(()) => ExitCode::from(exit_code::OK),
        Err(e) => {
            eprintln!("error: {e:#}");
            exit_code::of_error(&e)
        }
    }
}
