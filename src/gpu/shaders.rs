//! The shader table: every compute WGSL file, embedded at build time, by kernel name.

/// (kernel name = file stem = entry point, WGSL source).
pub const SHADERS: &[(&str, &str)] = &[
    ("icp_reduce", crate::kernels::icp_reduce::WGSL),
    ("icp_reduce_partials", crate::kernels::icp_reduce_partials::WGSL),
    ("nn_voxel_hash", crate::kernels::nn_voxel_hash::WGSL),
    ("project_points", include_str!("../../shaders/project_points.wgsl")),
    ("splat_depth", crate::kernels::splat_depth::WGSL),
    ("splat_depth_index", crate::kernels::splat_depth_index::WGSL),
    ("visibility_sample", include_str!("../../shaders/visibility_sample.wgsl")),
];

/// The WGSL source of a kernel by name.
pub fn shader_source(name: &str) -> Option<&'static str> {
    SHADERS.iter().find(|(n, _)| *n == name).map(|(_, s)| *s)
}
