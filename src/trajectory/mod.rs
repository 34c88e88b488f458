//! Time-indexed platform poses (`world_from_body(t)`), their interpolation and the file formats.

pub mod csv;
pub mod euroc;
mod format;
pub mod gps_time;
mod interpolate;
pub mod kitti;
pub mod sbet;
pub mod smrmsg;
pub(crate) mod text;
pub mod tum;

pub use format::{detect_trajectory_format, read_trajectory, unrecognised_trajectory, ReadOptions, TrajectoryFormat};
pub use interpolate::{Trajectory, TIME_TOLERANCE_S};
