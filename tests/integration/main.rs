//! georay's integration tests: one binary, one module per area.
#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests and benches fail loudly on broken fixtures")]

mod common;

mod architecture;
mod backproject_datasets;
mod camera_models;
mod camera_opencv;
mod colorize;
mod colorize_backends;
mod colorize_chunking;
mod colorize_cli;
mod colorize_diagnostics;
mod colorize_exposure;
mod colorize_gpu_vs_cpu;
mod colorize_kitti;
mod colorize_masks;
mod demo_cli;
mod depth_map_backends;
mod eval_associate;
mod eval_cli;
mod eval_four_dof;
mod eval_kitti_metric;
mod eval_parity;
mod gpu_context;
mod icp_reduce_backends;
mod inspect_cli;
mod io_bad_input;
mod io_formats;
mod io_interrupt;
mod io_las;
mod io_outputs;
mod io_valid_files;
mod kitti_projection;
mod project_files;
mod project_image_times;
mod project_points_backends;
mod qc_backproject;
mod qc_snapshots;
mod registration;
mod shader_validation;
mod sim_surface_ids;
mod sim_world;
mod splat_depth_index_backends;
mod trajectory_readers;
mod trajectory_sbet;
mod visibility_sample_backends;
