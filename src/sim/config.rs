//! Simulation configuration: scene, platform, rig, noise and calibration-error switches.

use serde::Serialize;

/// Which world to build.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "snake_case")]
pub enum SceneKind {
    /// Road corridor driven by a wheel-based MMS.
    Corridor,
    /// Agricultural plots flown by a UAV.
    Plots,
    /// A curved road with a work zone, worn paint, cones and parked cars, for lane QC (its LiDAR
    /// intensity falls off with range and incidence and is noisy).
    Lanes,
}

/// Which platform surveys the plots.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "snake_case")]
pub enum PlotsPlatform {
    /// A UAV 20 m above the field at 4 m/s.
    Uav,
    /// A high-clearance tractor along an alley at 1.5 m/s, sensors 3 m up.
    Tractor,
}

impl PlotsPlatform {
    /// Name written to the project file.
    pub fn name(self) -> &'static str {
        match self {
            Self::Uav => "uav",
            Self::Tractor => "tractor",
        }
    }
}

/// Everything `georay sim` can vary. `Default` is the demo's small corridor.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SimConfig {
    pub scene: SceneKind,
    /// Corridor or field length, metres.
    pub length_m: f64,
    /// Seed of every random choice (scene layout and noise).
    pub seed: u64,
    /// Camera image size, pixels.
    pub image_size_px: [u32; 2],
    /// Add the HDL-32E beside the VLP-16 (corridor only).
    pub two_lidars: bool,
    /// LiDAR 1-sigma range noise, metres (0 = off).
    pub lidar_range_sigma_m: f64,
    /// GNSS/INS position error random walk, metres per sqrt(second) (0 = off).
    pub gnss_position_walk_m_per_sqrt_s: f64,
    /// GNSS/INS attitude error random walk, radians per sqrt(second) (0 = off).
    pub ins_attitude_walk_rad_per_sqrt_s: f64,
    /// IMU noise on (white noise + bias random walk) or off.
    pub imu_noise: bool,
    /// IMU rate, Hz.
    pub imu_rate_hz: f64,
    /// Boresight error written into the delivered calibration of the first camera, degrees
    /// (the images are rendered with the true calibration): 0 = correct calibration.
    pub camera_boresight_error_deg: f64,
    /// Per-image exposure error: each image's pixels are scaled by `exp(sigma * n)`, n ~ N(0, 1)
    /// per image (auto-exposure / gain differences between shots), then clamped to 0..255; the gains
    /// are written to ground_truth/image_exposure.csv. 0 = every image at gain 1.
    pub image_exposure_sigma: f64,
    /// Write a per-pixel surface-id image beside each camera image (ground_truth/surface_ids/<camera>/
    /// <image>.png, 16-bit object ids, 65535 = sky): exact visibility truth for colorization.
    /// Off by default (and then left out of config.json, so default outputs stay as they were).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub surface_ids: bool,
    /// Write a KITTI-format scan sequence (velodyne .bin + poses + calib) of the first LiDAR.
    pub kitti_sequence: bool,
    /// Geodetic origin of the local ENU world (SBET output), degrees and metres.
    pub origin_lat_lon_h: [f64; 3],
    /// GPS seconds of week at the start of the drive.
    pub start_time_s: f64,
    /// Days after planting (plots scene).
    pub days_after_planting: f64,
    /// Platform of the plots scene (the corridor is always driven by the MMS car).
    pub plots_platform: PlotsPlatform,
    /// Plots whose plants were removed (destructive sampling) before this survey (plots scene).
    /// Empty by default (and then left out of config.json).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub plots_removed_plot_ids: Vec<u32>,
    /// Write the trajectory, IMU and image timestamps only: no image pixels, and LiDAR files with
    /// no points (planning a long corridor on paper). Off by default (and then left out of
    /// config.json).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub trajectory_only: bool,
    /// Capture only stations `[from, to)` metres along the drive of the same world (same seed and
    /// objects): the LiDAR revolutions starting and the images taken there, exactly as the full
    /// run has them. None (the default, left out of config.json) = the whole drive.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stretch_m: Option<[f64; 2]>,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            scene: SceneKind::Corridor,
            length_m: 120.0,
            seed: 1,
            image_size_px: [640, 400],
            two_lidars: false,
            lidar_range_sigma_m: 0.0,
            gnss_position_walk_m_per_sqrt_s: 0.0,
            ins_attitude_walk_rad_per_sqrt_s: 0.0,
            imu_noise: true,
            imu_rate_hz: 200.0,
            camera_boresight_error_deg: 0.0,
            image_exposure_sigma: 0.0,
            surface_ids: false,
            kitti_sequence: true,
            origin_lat_lon_h: [45.0, 7.0, 250.0],
            start_time_s: 302_400.0,
            days_after_planting: 30.0,
            plots_platform: PlotsPlatform::Uav,
            plots_removed_plot_ids: Vec::new(),
            trajectory_only: false,
            stretch_m: None,
        }
    }
}

impl SimConfig {
    /// The corridor layout this configuration builds.
    pub fn corridor_config(&self) -> super::corridor::CorridorConfig {
        super::corridor::CorridorConfig { length_m: self.length_m, seed: self.seed, ..Default::default() }
    }

    /// The lanes layout this configuration builds.
    pub fn lanes_config(&self) -> super::lanes_layout::LanesConfig {
        super::lanes_layout::LanesConfig::with_length(self.length_m)
    }

    /// The plot layout this configuration builds.
    pub fn plots_config(&self) -> super::plots::PlotsConfig {
        super::plots::PlotsConfig {
            length_m: self.length_m,
            seed: self.seed,
            days_after_planting: self.days_after_planting,
            ..Default::default()
        }
    }
}
