//! The process's one wgpu device, opened lazily on first use and handed to the library as a
//! `ResolvedBackend`: the library's [`georay::gpu::ProcessDevice`] (the Python module uses it too).

pub use georay::gpu::ProcessDevice as Device;
