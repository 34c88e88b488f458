//! The one place a wgpu device is made (GpuContext), the shader table, kernel and buffer helpers.

mod buffers;
mod context;
mod pipeline;
mod shaders;

pub use buffers::{
    map_bytes_within_binding, read_buffer, read_mapped, storage_buffer_from, storage_buffer_with_sentinel,
    uniform_buffer, SENTINEL_BYTE,
};
pub use context::{AdapterSummary, GpuContext};
pub use pipeline::ComputeKernel;
pub use shaders::{shader_source, SHADERS};
