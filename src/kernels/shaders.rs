//! The shader table: every compute WGSL file, embedded at build time, by kernel name.

/// (kernel name = file stem = entry point, WGSL source).
pub const SHADERS: &[(&str, &str)] = &[
    ("icp_reduce", super::icp_reduce::WGSL),
    ("icp_reduce_partials", super::icp_reduce_partials::WGSL),
    ("nn_voxel_hash", super::nn_voxel_hash::WGSL),
    ("project_points", super::project_points::WGSL),
    ("splat_depth", super::splat_depth::WGSL),
    ("splat_depth_index", super::splat_depth_index::WGSL),
    ("visibility_sample", super::visibility_sample::WGSL),
];

/// The WGSL source of a kernel by name.
pub fn shader_source(name: &str) -> Option<&'static str> {
    SHADERS.iter().find(|(n, _)| *n == name).map(|(_, s)| *s)
}
