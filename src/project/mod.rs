//! Project files (TOML) describing datasets: platform, trajectory, LiDARs and cameras with calibration;
//! and which shard of a job this process runs.

mod glob;
mod image_times;
pub mod kitti_calib;
pub mod project_file;
mod sensor_spec;
pub mod shard_index;
mod trajectory_spec;
mod validate;

pub use image_times::{check_image_folder, read_image_times, write_image_times, ImageFolderCheck, ImageTime};
pub use kitti_calib::{KittiCalib, KittiCalibKind, Matrix3x4, PinholeIntrinsics};
pub use project_file::{
    CameraModelKind, CameraModelSpec, CameraSpec, Dataset, FrameSpec, LidarSpec, MountingSpec, Project,
    SbetHeadingSpec, TrajectorySpec,
};
pub use validate::LIDAR_FORMATS;
