//! The process's one wgpu device, opened lazily on first use (the CLI and the Python module share
//! it); a failed open is remembered, never retried.

use std::sync::OnceLock;

use super::{GpuContext, ResolvedBackend};
use crate::{Backend, Error, Result};

/// Holds the device (or why there is none) once it was asked for. `Sync`, so a process may keep
/// one in a `static` (the Python module does).
#[derive(Default)]
pub struct ProcessDevice {
    opened: OnceLock<Result<GpuContext, Error>>,
}

impl ProcessDevice {
    /// Nothing opened yet.
    pub const fn new() -> Self {
        Self { opened: OnceLock::new() }
    }

    /// The device, opened now when it is the first ask.
    pub fn get(&self) -> Result<&GpuContext> {
        match self.opened.get_or_init(GpuContext::new) {
            Ok(ctx) => Ok(ctx),
            // The first failure is kept; later asks get the same kind and message.
            Err(Error::NoAdapter(message)) => Err(Error::NoAdapter(message.clone())),
            Err(Error::Gpu(message)) => Err(Error::Gpu(message.clone())),
            Err(other) => Err(Error::Gpu(other.to_string())),
        }
    }

    /// The device when one was opened already; never opens one.
    pub fn opened(&self) -> Option<&GpuContext> {
        self.opened.get().and_then(|r| r.as_ref().ok())
    }

    /// `backend` resolved against this device (opened only when `backend` is not Cpu).
    pub fn resolve(&self, backend: Backend) -> Result<ResolvedBackend<'_>> {
        ResolvedBackend::resolve(backend, || self.get())
    }

    /// [`Self::resolve`] for jobs that never draw: where no device is open yet, `Auto` on a CPU
    /// adapter takes the CPU twins without opening one (the answer is the same; lavapipe's device
    /// holds ~70 MiB the job would never use).
    pub fn resolve_compute(&self, backend: Backend) -> Result<ResolvedBackend<'_>> {
        if matches!(backend, Backend::Auto) && self.opened().is_none() && GpuContext::probe_cpu_adapter() == Some(true)
        {
            return Ok(ResolvedBackend::cpu());
        }
        self.resolve(backend)
    }
}
