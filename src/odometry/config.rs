//! Options of the odometry pipeline: one plain struct with grouped, documented defaults.

use serde::Serialize;

use crate::registration::IcpMethod;
use crate::{Error, Result};

/// Limits of motion validation (per second, so skipped scans scale them).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MotionLimits {
    /// Fastest plausible speed, m/s: a prediction or result moving faster is rejected.
    pub max_speed_mps: f64,
    /// Fastest plausible yaw rate (rotation about the sensor's up axis), deg/s.
    pub max_yaw_rate_degps: f64,
    /// Largest correction ICP may make to the prediction, metres...
    pub max_correction_m: f64,
    /// ...and degrees.
    pub max_correction_deg: f64,
    /// Smallest fraction of scan points with a map correspondence.
    pub min_fitness: f64,
    /// Largest RMS distance of those correspondences, metres.
    pub max_inlier_rmse_m: f64,
}

impl Default for MotionLimits {
    fn default() -> Self {
        Self {
            max_speed_mps: 40.0,
            max_yaw_rate_degps: 120.0,
            max_correction_m: 2.0,
            max_correction_deg: 10.0,
            min_fitness: 0.3,
            max_inlier_rmse_m: 1.0,
        }
    }
}

/// Options of [`super::Odometry`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OdometryConfig {
    /// Scan points closer than this are dropped (the vehicle itself), metres.
    pub min_range_m: f64,
    /// Scan points farther than this are dropped, metres.
    pub max_range_m: f64,
    /// The deskewed scan is downsampled to this voxel before registration and map insertion, metres.
    pub scan_voxel_m: f64,
    /// Base voxel of the multi-scale ICP (stages at 2.5, 1.5, 1.0 times it), metres.
    pub registration_voxel_m: f64,
    /// ICP metric.
    pub icp_method: IcpMethod,
    /// ICP iterations at most per stage.
    pub max_iterations: usize,
    /// Local map voxel edge, metres.
    pub map_voxel_m: f64,
    /// Local map points per voxel at most.
    pub map_max_points_per_voxel: usize,
    /// Local map voxels farther than this from the sensor are dropped, metres.
    pub map_max_distance_m: f64,
    /// Motion-compensate each sweep with its per-point times (when the scans have them).
    pub deskew: bool,
    /// Validation limits.
    pub limits: MotionLimits,
    /// Standard deviation of an accepted ICP position for the filter update, metres...
    pub lidar_position_sigma_m: f64,
    /// ...and of its attitude, degrees.
    pub lidar_attitude_sigma_deg: f64,
    /// Along the axis a degenerate registration leaves free, the position's standard deviation, metres.
    pub degenerate_position_sigma_m: f64,
}

impl Default for OdometryConfig {
    fn default() -> Self {
        Self {
            min_range_m: 2.0,
            max_range_m: 100.0,
            scan_voxel_m: 0.5,
            registration_voxel_m: 0.5,
            icp_method: IcpMethod::PointToPlane,
            max_iterations: 30,
            map_voxel_m: 1.0,
            map_max_points_per_voxel: 20,
            map_max_distance_m: 100.0,
            deskew: true,
            limits: MotionLimits::default(),
            lidar_position_sigma_m: 0.05,
            lidar_attitude_sigma_deg: 0.2,
            degenerate_position_sigma_m: 10.0,
        }
    }
}

impl OdometryConfig {
    /// Every value in its valid range (an invalid one is an error before any work).
    pub fn validate(&self) -> Result<()> {
        let l = &self.limits;
        let positive = [
            ("max range (m)", self.max_range_m),
            ("scan voxel (m)", self.scan_voxel_m),
            ("registration voxel (m)", self.registration_voxel_m),
            ("map voxel (m)", self.map_voxel_m),
            ("map max distance (m)", self.map_max_distance_m),
            ("max speed (m/s)", l.max_speed_mps),
            ("max yaw rate (deg/s)", l.max_yaw_rate_degps),
            ("max correction (m)", l.max_correction_m),
            ("max correction (deg)", l.max_correction_deg),
            ("max inlier RMSE (m)", l.max_inlier_rmse_m),
            ("LiDAR position sigma (m)", self.lidar_position_sigma_m),
            ("LiDAR attitude sigma (deg)", self.lidar_attitude_sigma_deg),
            ("degenerate position sigma (m)", self.degenerate_position_sigma_m),
        ];
        if let Some((name, v)) = positive.iter().find(|(_, v)| !(v.is_finite() && *v > 0.0)) {
            return Err(Error::InvalidInput(format!("odometry {name} must be positive and finite, got {v}")));
        }
        if !(self.min_range_m.is_finite() && self.min_range_m >= 0.0 && self.min_range_m < self.max_range_m) {
            return Err(Error::InvalidInput(format!(
                "min range {} m must be >= 0 and below the max range {} m",
                self.min_range_m, self.max_range_m
            )));
        }
        if !(0.0..=1.0).contains(&l.min_fitness) {
            return Err(Error::InvalidInput(format!("min fitness must be within [0, 1], got {}", l.min_fitness)));
        }
        if self.max_iterations == 0 || self.map_max_points_per_voxel == 0 {
            return Err(Error::InvalidInput("ICP iterations and map points per voxel must be at least 1".into()));
        }
        Ok(())
    }
}
