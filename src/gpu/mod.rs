//! The one place a wgpu device is made (GpuContext), the shader table and buffer helpers.

mod buffers;
mod context;
mod shaders;

pub use buffers::{read_buffer, read_mapped, storage_buffer_with_sentinel, SENTINEL_BYTE};
pub use context::{AdapterSummary, GpuContext};
pub use shaders::{shader_source, SHADERS};
