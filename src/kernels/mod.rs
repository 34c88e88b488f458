//! One module per WGSL entry point: a pipeline struct with `new(&GpuContext)` and `dispatch`.

pub mod icp_reduce;
pub mod icp_reduce_partials;
pub mod nn_voxel_hash;
pub mod project_points;
mod shaders;
pub mod splat_depth;
pub mod splat_depth_index;
pub mod visibility_sample;

pub use shaders::{shader_source, SHADERS};
