//! GpuContext: adapter selection, device creation with the adapter's own limits, and its report.

use serde::Serialize;

use crate::{Error, Result};

/// What to install when no adapter exists (named in the error).
const INSTALL_HINT: &str = "install a Vulkan driver: on Debian/Ubuntu `apt-get install mesa-vulkan-drivers \
     libvulkan1` gives lavapipe (software Vulkan); or use --backend cpu";

/// Devices made by [`GpuContext::new`] in this process.
static DEVICES_CREATED: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// Adapter facts reported to users (`georay gpu-info`, `--json` summaries, benches).
#[derive(Debug, Clone, Serialize)]
pub struct AdapterSummary {
    /// Adapter name, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
    pub name: String,
    /// "Cpu", "DiscreteGpu", "IntegratedGpu", ...
    pub device_type: String,
    /// Graphics API backend, e.g. "Vulkan".
    pub backend: String,
    /// Driver name and info.
    pub driver: String,
    /// Largest storage buffer binding, bytes (128 MiB on lavapipe).
    pub max_storage_buffer_binding_size: u64,
    /// Largest buffer, bytes.
    pub max_buffer_size: u64,
    /// Largest workgroup count per dimension.
    pub max_compute_workgroups_per_dimension: u32,
    /// 64-bit atomic min/max on storage buffers (depth|index splatting).
    pub has_int64_atomic_min_max: bool,
}

/// A wgpu device and queue plus what was learnt about the adapter. Kernels take `&GpuContext`.
pub struct GpuContext {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// Adapter facts.
    pub adapter: AdapterSummary,
    /// True when the adapter is a CPU device (lavapipe/llvmpipe, SwiftShader).
    pub is_cpu_adapter: bool,
}

impl GpuContext {
    /// Make the device on the best adapter (high performance preference); honours `WGPU_BACKEND`
    /// and `WGPU_ADAPTER_NAME`. Fails with the package to install when none exists.
    pub fn new() -> Result<Self> {
        pollster::block_on(Self::new_async())
    }

    async fn new_async() -> Result<Self> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let adapter = instance
            .request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::HighPerformance,
                ..Default::default()
            })
            .await
            .map_err(|e| Error::NoAdapter(format!("{e}; {INSTALL_HINT}")))?;
        let info = adapter.get_info();
        let wanted = wgpu::Features::SHADER_INT64 | wgpu::Features::SHADER_INT64_ATOMIC_MIN_MAX;
        let features = adapter.features() & wanted;
        // Without the adapter's own limits max_buffer_size stays at the 256 MiB default.
        let limits = adapter.limits();
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("georay"),
                required_features: features,
                required_limits: limits.clone(),
                experimental_features: wgpu::ExperimentalFeatures::disabled(),
                memory_hints: wgpu::MemoryHints::Performance,
                trace: wgpu::Trace::Off,
            })
            .await
            .map_err(|e| Error::Gpu(format!("request_device on {}: {e}", info.name)))?;
        DEVICES_CREATED.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let is_cpu_adapter = info.device_type == wgpu::DeviceType::Cpu;
        let adapter = AdapterSummary {
            name: info.name.clone(),
            device_type: format!("{:?}", info.device_type),
            backend: format!("{:?}", info.backend),
            driver: format!("{} {}", info.driver, info.driver_info).trim().to_string(),
            max_storage_buffer_binding_size: limits.max_storage_buffer_binding_size,
            max_buffer_size: limits.max_buffer_size,
            max_compute_workgroups_per_dimension: limits.max_compute_workgroups_per_dimension,
            has_int64_atomic_min_max: features.contains(wgpu::Features::SHADER_INT64_ATOMIC_MIN_MAX),
        };
        tracing::info!(adapter = %adapter.name, kind = %adapter.device_type, "GPU device ready");
        Ok(Self { device, queue, adapter, is_cpu_adapter })
    }

    /// wgpu devices this process has created (a whole `georay` run makes at most one).
    pub fn devices_created() -> usize {
        DEVICES_CREATED.load(std::sync::atomic::Ordering::Relaxed)
    }

    /// Largest storage binding in bytes.
    pub fn max_binding_bytes(&self) -> u64 {
        self.adapter.max_storage_buffer_binding_size.min(self.adapter.max_buffer_size)
    }

    /// Items per one-dimensional dispatch of `workgroup_size`-wide workgroups whose largest
    /// per-item binding takes `bytes_per_item`: under the binding and workgroup-count limits, and
    /// at most 2^22 (so one dispatch stays short).
    pub fn max_items_per_dispatch(&self, bytes_per_item: u64, workgroup_size: u32) -> usize {
        let by_binding = self.max_binding_bytes() / bytes_per_item;
        let by_groups = u64::from(self.adapter.max_compute_workgroups_per_dimension) * u64::from(workgroup_size);
        by_binding.min(by_groups).min(1 << 22) as usize
    }
}
