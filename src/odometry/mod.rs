//! LiDAR(-inertial) odometry over scan sequences: deskewing, a bounded voxel-hash local map,
//! scan-to-map multi-scale ICP seeded by the IMU filter (or constant velocity), motion validation,
//! the streamed merged map.

mod config;
mod deskew;
mod fine_target;
#[cfg(test)]
mod fine_target_registration_tests;
mod imu_log;
mod imu_motion;
mod local_map;
mod map_writer;
mod pipeline;
mod project_input;
mod run;
mod scan_record;
mod sequence;
mod validate;

pub use config::{MotionLimits, OdometryConfig};
pub use deskew::{deskew, SweepMotion};
pub use imu_log::{ImuLog, ImuLogWarnings, ImuReading, IMU_CSV_HEADER};
pub use imu_motion::ImuMotion;
pub use local_map::LocalMap;
pub use map_writer::MapWriter;
pub use pipeline::Odometry;
pub use run::{run_odometry, ImuSource, OdometryRunOptions, OdometryRunSummary, ODOMETRY_OUTPUTS};
pub use scan_record::{PredictionSource, RegistrationSummary, ScanOutput, ScanRecord, ScanStatus};
pub use sequence::{pose_from_json, read_sequence_json, KittiSequence, Scan, SequenceInfo};
pub use validate::{check_motion, check_registration, yaw_and_angle_deg};
