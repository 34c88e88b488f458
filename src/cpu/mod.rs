//! The CPU twin of each kernel: same name, same inputs and outputs, same f32 arithmetic, rayon-parallel.

pub mod icp_reduce;
pub mod icp_reduce_partials;
pub mod nn_voxel_hash;
pub mod project_points;
pub mod splat_depth;
pub mod splat_depth_index;
pub mod visibility_sample;
