//! What odometry reports per scan: its status, where its prediction came from, the registration
//! numbers, and the processed scan's points.

use glam::DVec3;
use serde::Serialize;

use crate::geometry::Pose;

/// What happened to a scan.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ScanStatus {
    /// The first scan: it defines the world frame and starts the map.
    First,
    /// Registered and validated: its pose is the registration's.
    Accepted,
    /// Registration failed or was invalid: its pose is the prediction's.
    Rejected,
    /// Missing, unreadable or empty: its pose is the prediction's.
    Skipped,
}

/// Where a scan's prediction came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PredictionSource {
    /// Nothing to predict from (the first scan).
    None,
    /// The IMU filter.
    Imu,
    /// The last accepted motion, repeated.
    ConstantVelocity,
}

/// The registration numbers of a scan.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RegistrationSummary {
    pub iterations: usize,
    pub fitness: f64,
    pub inlier_rmse_m: f64,
    pub correspondences: usize,
    pub converged: bool,
    pub degenerate: bool,
}

/// One line of the per-scan log.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScanRecord {
    pub scan: usize,
    pub time_s: f64,
    pub status: ScanStatus,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    pub prediction: PredictionSource,
    /// True when ICP started from the last accepted motion because the prediction broke a limit.
    pub init_fallback: bool,
    pub deskewed: bool,
    /// Points read, then used for registration (range-cropped, downsampled).
    pub points_read: usize,
    pub points_used: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub registration: Option<RegistrationSummary>,
    /// Motion from the previous scan's pose: metres, yaw degrees (about the LiDAR's z axis).
    pub step_m: f64,
    pub step_yaw_deg: f64,
    /// How far the result moved from the ICP start, metres and degrees.
    pub correction_m: f64,
    pub correction_deg: f64,
    /// Normalised innovation squared of the filter update (6 degrees of freedom).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nis: Option<f64>,
    pub map_points: usize,
    /// The scan's pose, `lidar0_from_lidar` at its sweep start.
    #[serde(skip)]
    pub world_from_lidar: Pose,
}

/// A processed scan: its record and, for a scan that went into the map, its deskewed points in
/// the world frame with their reflectance.
#[derive(Debug, Clone)]
pub struct ScanOutput {
    pub record: ScanRecord,
    pub points_in_world_m: Vec<DVec3>,
    pub reflectance: Vec<f32>,
}
