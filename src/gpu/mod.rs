//! The one place a wgpu device is made (GpuContext), the resolved backend, kernel and buffer helpers.
//! It knows no kernel: each kernel module hands [`ComputeKernel`] its own WGSL.

mod buffers;
mod context;
mod pipeline;
mod process_device;
mod resolved;

pub use buffers::{
    map_bytes_within_binding, read_buffer, read_mapped, storage_buffer_from, storage_buffer_with_sentinel,
    uniform_buffer, SENTINEL_BYTE,
};
pub use context::{AdapterSummary, GpuContext, GpuOptions, ENV_MAX_BINDING_BYTES, ENV_NO_INT64_ATOMICS};
pub use pipeline::ComputeKernel;
pub use process_device::ProcessDevice;
pub use resolved::{Compute, ResolvedBackend};
