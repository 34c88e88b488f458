//! georay: fuse LiDAR point clouds, camera images and trajectories from mobile mapping systems,
//! with WGSL compute kernels through wgpu and a rayon CPU twin of every kernel.
//!
//! Host geometry is f64 throughout; transforms are named `a_from_b` so that
//! `point_in_a = a_from_b * point_in_b`.

pub mod backend;
pub mod camera;
pub mod cpu;
pub mod error;
pub mod eval;
pub mod fusion;
pub mod geometry;
pub mod gpu;
pub mod inspect;
pub mod io;
pub mod kernels;
pub mod project;
pub mod reference;
pub mod registration;
pub mod report;
pub mod sim;
pub mod trajectory;

pub use backend::Backend;
pub use error::{Error, Result};
