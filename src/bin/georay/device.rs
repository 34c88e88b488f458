//! The process's one wgpu device, opened lazily on first use and handed to the library as a
//! [`ResolvedBackend`]; a failed open is remembered, never retried.

use std::cell::OnceCell;

use georay::gpu::{GpuContext, ResolvedBackend};
use georay::{Backend, Error};

/// Holds the device (or why there is none) once it was asked for.
#[derive(Default)]
pub struct Device {
    opened: OnceCell<Result<GpuContext, Error>>,
}

impl Device {
    /// The device, opened now when it is the first ask.
    pub fn get(&self) -> georay::Result<&GpuContext> {
        match self.opened.get_or_init(GpuContext::new) {
            Ok(ctx) => Ok(ctx),
            // The first failure is kept; later asks get the same kind and message.
            Err(Error::NoAdapter(message)) => Err(Error::NoAdapter(message.clone())),
            Err(Error::Gpu(message)) => Err(Error::Gpu(message.clone())),
            Err(other) => Err(Error::Gpu(other.to_string())),
        }
    }

    /// `backend` resolved against this device (opened only when `backend` is not Cpu).
    pub fn resolve(&self, backend: Backend) -> georay::Result<ResolvedBackend<'_>> {
        ResolvedBackend::resolve(backend, || self.get())
    }
}
