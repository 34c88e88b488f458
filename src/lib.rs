//! georay: fuse LiDAR point clouds, camera images and trajectories from mobile mapping systems,
//! with WGSL compute kernels through wgpu and a rayon CPU twin of every kernel.
//!
//! Host geometry is f64 throughout; transforms are named `a_from_b` so that
//! `point_in_a = a_from_b * point_in_b`.
//!
//! # Layers
//! Read the crate bottom up; a module imports only modules of its own layer or below, no two
//! folders and no two files import each other (`tests/integration/architecture.rs` checks it):
//!
//! | layer | modules | what |
//! |---|---|---|
//! | 0 | `error`, `backend` | the error type, the backend choice |
//! | 1 | `geometry`, `camera`, `io`, `gpu` | f64 poses and linear algebra, the voxel-hash layout, camera models, file formats, the one device |
//! | 2 | `trajectory`, `project` | time-indexed poses and their readers, project files |
//! | 3 | `kernels` | one pipeline per WGSL entry point and the shader table (no algorithm) |
//! | 4 | `cpu`, `reference` | each kernel's CPU twin; the f64 oracles (feature `reference`, tests only) |
//! | 5 | `registration`, `eval`, `fusion`, `inspect` | ICP, trajectory evaluation, colorization / QC queries, file summaries |
//! | 6 | `odometry`, `ekf`, `vo`, `apps`, `objects` | scan sequences, lanes and plots, the object map |
//! | 7 | `sim` | synthetic scenes and drives with exact truth |
//! | 8 | `report`, `render_jobs` | all drawing (on `georay-render`), QC reports, batch rendering |
//! | 9 | `shard` | plan / run-shard / merge across machines |
//! | 10 | `bin/georay` | the CLI: parses arguments, opens at most one device, prints |
//!
//! Registration's CPU backend is the f64 gather over `registration::VoxelHashGrid` (with the
//! certified correspondence cache); `cpu::icp_reduce` and `cpu::nn_voxel_hash` are the f32 twins of
//! the GPU kernels and serve as their test oracles, not as a production path.

pub mod apps;
pub mod backend;
pub mod camera;
pub mod cpu;
pub mod ekf;
pub mod error;
pub mod eval;
pub mod fusion;
pub mod geometry;
pub mod gpu;
pub mod inspect;
pub mod io;
pub mod kernels;
pub mod objects;
pub mod odometry;
pub mod project;
#[cfg(feature = "reference")]
pub mod reference;
pub mod registration;
pub mod render_jobs;
pub mod report;
pub mod shard;
pub mod sim;
pub mod trajectory;

pub use backend::Backend;
pub use error::{Error, Result};
