//! Fusion of the 3D and 2D modalities through the sensor model: projection, later colorization,
//! backprojection queries and multi-ray intersection.

pub mod backproject;
pub mod camera_mask;
pub mod check_point_file;
pub mod colorize;
pub mod colorize_bins;
pub mod colorize_blend;
pub mod colorize_diagnosis;
pub mod colorize_exposure;
pub mod colorize_images;
pub mod colorize_normal_grid;
pub mod colorize_normals;
pub mod colorize_occluders;
pub mod colorize_options;
pub mod colorize_output;
pub mod colorize_summary;
pub mod depth_map;
pub mod depth_map_separable;
pub mod image_catalog;
pub mod intersect;
pub mod point_bins;
pub mod project_batch;
pub mod projection;
pub mod qc;
pub mod qc_observed;
pub mod qc_residuals;
pub mod sensors;
pub mod visibility;
