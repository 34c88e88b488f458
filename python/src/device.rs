//! One device per process, as in the CLI: the library's `ProcessDevice` in a static, opened on the
//! first call that needs it; `backend="cpu" | "gpu" | "auto"` resolved against it.

use georay::gpu::{ProcessDevice, ResolvedBackend};
use georay::Backend;
use pyo3::prelude::*;

use crate::errors::{raise, IntoPy};

/// The process's device (the CLI's `Device`, shared by every call of the module).
pub static DEVICE: ProcessDevice = ProcessDevice::new();

/// `"cpu" | "gpu" | "auto"` as a [`Backend`].
pub fn backend_arg(name: &str) -> PyResult<Backend> {
    match name.to_ascii_lowercase().as_str() {
        "cpu" => Ok(Backend::Cpu),
        "gpu" => Ok(Backend::Gpu),
        "auto" => Ok(Backend::Auto),
        _ => Err(raise("InvalidInputError", format!("backend must be \"cpu\", \"gpu\" or \"auto\", got {name:?}"))),
    }
}

/// `backend` resolved against the process's device (opened only when not "cpu").
pub fn resolve(backend: &str) -> PyResult<ResolvedBackend<'static>> {
    DEVICE.resolve(backend_arg(backend)?).py_err()
}

/// What `backend` resolves to on this machine: `{"backend": "cpu" | "gpu", "adapter": name or
/// None, "is_cpu_adapter": bool or None}` (opens the device unless backend is "cpu").
#[pyfunction]
#[pyo3(signature = (backend = "auto"))]
pub fn device_info(py: Python<'_>, backend: &str) -> PyResult<Py<PyAny>> {
    let resolved = py.detach(|| resolve(backend))?;
    let dict = pyo3::types::PyDict::new(py);
    dict.set_item("backend", if resolved.kernel_device().is_some() { "gpu" } else { "cpu" })?;
    dict.set_item("adapter", resolved.device().map(|d| d.adapter.name.clone()))?;
    dict.set_item("is_cpu_adapter", resolved.device().map(|d| d.is_cpu_adapter))?;
    Ok(dict.into_any().unbind())
}
