//! The IMU error-state Kalman filter (15 states, Sola 2017) that seeds and fuses LiDAR odometry.

mod eskf;
pub mod matrix;

pub use eskf::{
    error_state, pose_measurement_covariance, rotvec_from_quat, Covariance, Eskf, ImuNoiseDensities, NominalState,
    PoseUpdate, DAB, DP, DTHETA, DV, DWB, ERROR_STATE_DIM,
};
