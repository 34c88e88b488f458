//! Synthetic mobile-mapping worlds with exact ground truth: scenes, platforms, LiDAR and cameras.
//!
//! # Simulated odometry sequences (`georay sim --scene sequence`)
//! - [`sequence_world::SequenceConfig`] (path, LiDAR, IMU rate and noise, degraded stretch, excerpt,
//!   seed) -> [`sequence_world::build_sequence_world`] -> [`sequence_world::SequenceWorld`]: the
//!   [`path_scene::PathScene`] (ray-castable, [`interfaces::RayCast`]), the
//!   [`path_motion::PathMotion`] ([`interfaces::BodyMotion`]: `world_from_body(t)`, velocity), the
//!   LiDAR with its true mounting, the degraded stretches and time/station tables.
//! - [`sequence::write_sequence`] writes the KITTI-style folder (format in [`sequence`]'s module doc
//!   and [`sequence::SequenceMeta`], the `sequence.json`).
//! - Paths: [`path_source::kitti_path`] (a KITTI ground truth converted to a ground-vehicle path, an
//!   excerpt by arc length) and [`path_source::corridor_path`]; [`path_motion::PathMotion::new`]
//!   replays any [`path_source::PathSamples`].
//! - Streets: [`path_layout::lay_path_scene`] lays road, sidewalks, facades, poles, trees, parked cars
//!   and a [`path_layout::DegradeKind`] stretch along any [`path_index::PathIndex`].
//! - Sensors: [`lidar::simulate_revolution`] and [`imu::simulate_imu_with_biases`] take any
//!   `RayCast` scene and `BodyMotion`; [`lidar::LidarModel::hdl64e`] is the 64-beam head.

pub mod camera_render;
pub mod check_points;
pub mod config;
pub mod corridor;
pub mod generate;
pub mod imu;
pub mod interfaces;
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
pub mod path_index;
pub mod path_layout;
pub mod path_motion;
pub mod path_scene;
pub mod path_source;
pub mod plane_grid;
pub mod platform;
pub mod plots;
pub mod plots_series;
pub mod primitives;
pub mod registration_truth;
pub mod rig;
pub mod scene;
pub mod sequence;
pub mod sequence_world;
pub mod stretch;
pub mod surface_ids;
pub mod truth;
pub mod world;

pub use config::{PlotsPlatform, SceneKind, SimConfig};
pub use generate::{generate, SimSummary};
pub use world::{build_world, World};
