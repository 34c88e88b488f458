//! Independent f64 oracles used by tests to check the kernels and their CPU twins.

pub mod icp_reduce;
pub mod nearest;
pub mod object_position;
pub mod project_points;
pub mod splat_depth;
pub mod splat_depth_index;
pub mod visibility_sample;
