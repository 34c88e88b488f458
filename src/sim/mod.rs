//! Synthetic mobile-mapping worlds with exact ground truth: scenes, platforms, LiDAR and cameras.

pub mod camera_render;
pub mod check_points;
pub mod config;
pub mod corridor;
pub mod generate;
pub mod imu;
pub mod lanes_intensity;
pub mod lanes_layout;
pub mod lanes_road;
pub mod lanes_score;
pub mod lanes_truth;
pub mod lidar;
pub mod materials;
pub mod noise;
pub mod object_detections;
pub mod outputs;
pub mod platform;
pub mod plots;
pub mod plots_series;
pub mod primitives;
pub mod registration_truth;
pub mod rig;
pub mod scene;
pub mod surface_ids;
pub mod truth;
pub mod world;

pub use config::{PlotsPlatform, SceneKind, SimConfig};
pub use generate::{generate, SimSummary};
pub use world::{build_world, World};
