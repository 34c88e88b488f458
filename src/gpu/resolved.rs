//! Where the kernels of one job run, resolved once per process: the CPU twin or the GPU, plus the
//! process's one device for whoever needs it (the renderer draws with it even when compute runs on
//! the CPU twin).

use super::GpuContext;
use crate::{Backend, Result};

/// Where compute kernels run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Compute {
    /// The rayon CPU twins.
    Cpu,
    /// The WGSL kernels on the device.
    Gpu,
}

/// A [`Backend`] resolved against the process's device: `compute` says where kernels run; `device`
/// is the one device (None when none was opened or none exists). `compute == Gpu` implies a device.
#[derive(Clone, Copy)]
pub struct ResolvedBackend<'a> {
    compute: Compute,
    device: Option<&'a GpuContext>,
}

impl std::fmt::Debug for ResolvedBackend<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let adapter = self.device.map(|d| d.adapter.name.as_str());
        f.debug_struct("ResolvedBackend").field("compute", &self.compute).field("device", &adapter).finish()
    }
}

impl<'a> ResolvedBackend<'a> {
    /// Compute on the CPU twins, no device.
    pub fn cpu() -> Self {
        Self { compute: Compute::Cpu, device: None }
    }

    /// Compute on the CPU twins; `device` stays available (e.g. for drawing).
    pub fn cpu_with_device(device: Option<&'a GpuContext>) -> Self {
        Self { compute: Compute::Cpu, device }
    }

    /// Compute on `device`.
    pub fn gpu(device: &'a GpuContext) -> Self {
        Self { compute: Compute::Gpu, device: Some(device) }
    }

    /// Resolve `backend`, calling `open_device` (the process's one device, opened lazily by the
    /// caller) only when it is not Cpu. `Auto` takes the GPU only for a real (non-CPU) adapter (on a
    /// 2-core machine lavapipe is slower than rayon) and keeps the device it opened for drawing.
    pub fn resolve(backend: Backend, open_device: impl FnOnce() -> Result<&'a GpuContext>) -> Result<Self> {
        match backend {
            Backend::Cpu => Ok(Self::cpu()),
            Backend::Gpu => open_device().map(Self::gpu),
            Backend::Auto => match open_device() {
                Ok(d) if !d.is_cpu_adapter => Ok(Self::gpu(d)),
                Ok(d) => Ok(Self::cpu_with_device(Some(d))),
                Err(e) => {
                    tracing::debug!("backend auto: no device ({e}); CPU twins");
                    Ok(Self::cpu())
                }
            },
        }
    }

    /// Where kernels run.
    pub fn compute(&self) -> Compute {
        self.compute
    }

    /// The device kernels run on (Some only when `compute == Gpu`).
    pub fn kernel_device(&self) -> Option<&'a GpuContext> {
        match self.compute {
            Compute::Gpu => self.device,
            Compute::Cpu => None,
        }
    }

    /// The process's device whatever `compute` says (None when none is open).
    pub fn device(&self) -> Option<&'a GpuContext> {
        self.device
    }

    /// "gpu (<adapter>)" or "cpu".
    pub fn describe(&self) -> String {
        match self.kernel_device() {
            Some(d) => format!("gpu ({})", d.adapter.name),
            None => "cpu".into(),
        }
    }
}
