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

/// Set to 1 to open the device as if the adapter had no 64-bit atomic min/max (tests, drivers that
/// advertise but break them).
pub const ENV_NO_INT64_ATOMICS: &str = "GEORAY_GPU_NO_INT64_ATOMICS";
/// Set to a byte count to open the device with at most that storage binding size (to test the
/// chunking a smaller adapter needs).
pub const ENV_MAX_BINDING_BYTES: &str = "GEORAY_GPU_MAX_BINDING_BYTES";

/// How to open the device: the adapter's features and limits, or less of them.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct GpuOptions {
    /// Leave SHADER_INT64_ATOMIC_MIN_MAX off even where the adapter has it ([`ENV_NO_INT64_ATOMICS`]).
    pub without_int64_atomics: bool,
    /// Ask for at most this storage binding size in bytes; None: the adapter's ([`ENV_MAX_BINDING_BYTES`]).
    pub max_storage_binding_bytes: Option<u64>,
}

impl GpuOptions {
    /// The options the environment asks for; a value that is not understood is an error.
    pub fn from_env() -> Result<Self> {
        let without_int64_atomics = match std::env::var(ENV_NO_INT64_ATOMICS).ok().as_deref() {
            None | Some("") | Some("0") => false,
            Some("1") => true,
            Some(other) => {
                return Err(Error::InvalidInput(format!("{ENV_NO_INT64_ATOMICS}={other}: expected 0 or 1")));
            }
        };
        let max_storage_binding_bytes = match std::env::var(ENV_MAX_BINDING_BYTES).ok().filter(|v| !v.is_empty()) {
            None => None,
            Some(v) => Some(v.parse::<u64>().ok().filter(|&b| b >= MIN_BINDING_BYTES).ok_or_else(|| {
                Error::InvalidInput(format!(
                    "{ENV_MAX_BINDING_BYTES}={v}: expected a byte count >= {MIN_BINDING_BYTES}"
                ))
            })?),
        };
        Ok(Self { without_int64_atomics, max_storage_binding_bytes })
    }
}

/// Smallest storage binding a device is opened with (the kernels' uniform-sized records must fit).
const MIN_BINDING_BYTES: u64 = 4096;

/// What the device reported after it was made: its loss, and errors no error scope caught (wgpu's
/// default handler panics on those; georay records them and fails the next readback instead).
#[derive(Debug, Default)]
struct DeviceHealth {
    lost: std::sync::Mutex<Option<String>>,
    uncaptured: std::sync::Mutex<Option<String>>,
}

/// The health of every device alive in this process, so a readback (which sees only the
/// `wgpu::Device`) can fail on a lost device or an uncaught error instead of returning stale bytes.
/// Entries leave with their [`GpuContext`].
static HEALTH: std::sync::Mutex<Vec<(wgpu::Device, std::sync::Arc<DeviceHealth>)>> = std::sync::Mutex::new(Vec::new());

/// [`GpuContext::check_healthy`] for whichever context owns `device` (Ok for an unknown device).
pub(crate) fn check_device(device: &wgpu::Device) -> Result<()> {
    let registry = HEALTH.lock().unwrap_or_else(|e| e.into_inner());
    match registry.iter().find(|(d, _)| d == device) {
        Some((_, health)) => health.check(),
        None => Ok(()),
    }
}

impl DeviceHealth {
    fn check(&self) -> Result<()> {
        let lost = self.lost.lock().unwrap_or_else(|e| e.into_inner()).clone();
        if let Some(reason) = lost {
            return Err(Error::Gpu(format!(
                "device lost ({reason}); its results are gone: rerun, or use --backend cpu"
            )));
        }
        let uncaptured = self.uncaptured.lock().unwrap_or_else(|e| e.into_inner()).clone();
        match uncaptured {
            Some(error) => Err(Error::Gpu(format!("a GPU command failed: {error}"))),
            None => Ok(()),
        }
    }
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
    health: std::sync::Arc<DeviceHealth>,
}

/// The adapter georay opens: the best one (high-performance preference) of the backends
/// `WGPU_BACKEND` allows (`WGPU_ADAPTER_NAME` picks by name).
async fn best_adapter() -> std::result::Result<wgpu::Adapter, wgpu::RequestAdapterError> {
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    instance
        .request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            ..Default::default()
        })
        .await
}

impl GpuContext {
    /// Make the device on the best adapter (high performance preference); honours `WGPU_BACKEND`
    /// and `WGPU_ADAPTER_NAME`. Fails with the package to install when none exists.
    /// Takes [`GpuOptions::from_env`].
    pub fn new() -> Result<Self> {
        Self::with_options(&GpuOptions::from_env()?)
    }

    /// [`Self::new`] with explicit options (the environment is not read).
    pub fn with_options(options: &GpuOptions) -> Result<Self> {
        pollster::block_on(Self::new_async(options))
    }

    async fn new_async(options: &GpuOptions) -> Result<Self> {
        let adapter = best_adapter().await.map_err(|e| Error::NoAdapter(format!("{e}; {INSTALL_HINT}")))?;
        let info = adapter.get_info();
        let mut wanted = wgpu::Features::SHADER_INT64 | wgpu::Features::SHADER_INT64_ATOMIC_MIN_MAX;
        if options.without_int64_atomics {
            wanted.remove(wgpu::Features::SHADER_INT64_ATOMIC_MIN_MAX);
        }
        let features = adapter.features() & wanted;
        // Without the adapter's own limits max_buffer_size stays at the 256 MiB default.
        let mut limits = adapter.limits();
        if let Some(cap) = options.max_storage_binding_bytes {
            limits.max_storage_buffer_binding_size = limits.max_storage_buffer_binding_size.min(cap);
        }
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
        let health = std::sync::Arc::new(DeviceHealth::default());
        let on_lost = std::sync::Arc::clone(&health);
        device.set_device_lost_callback(move |reason, message| {
            tracing::error!("GPU device lost ({reason:?}): {message}");
            *on_lost.lost.lock().unwrap_or_else(|e| e.into_inner()) = Some(format!("{reason:?}: {message}"));
        });
        let on_error = std::sync::Arc::clone(&health);
        device.on_uncaptured_error(std::sync::Arc::new(move |error: wgpu::Error| {
            tracing::error!("GPU error outside an error scope: {error}");
            on_error.uncaptured.lock().unwrap_or_else(|e| e.into_inner()).get_or_insert_with(|| error.to_string());
        }));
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
        HEALTH.lock().unwrap_or_else(|e| e.into_inner()).push((device.clone(), std::sync::Arc::clone(&health)));
        Ok(Self { device, queue, adapter, is_cpu_adapter, health })
    }

    /// Ok while the device works; after a loss (driver reset, `Device::destroy`) or an error no
    /// error scope caught, an [`Error::Gpu`] saying so and what to do.
    pub fn check_healthy(&self) -> Result<()> {
        self.health.check().map_err(|e| Error::Gpu(format!("{}: {e}", self.adapter.name)))
    }

    /// Whether 64-bit atomic min/max are available (the `splat_depth_index` kernel needs them;
    /// callers fall back to the u32 `splat_depth` where they are not).
    pub fn has_int64_atomics(&self) -> bool {
        self.adapter.has_int64_atomic_min_max
    }

    /// Whether the adapter [`Self::new`] would pick is a CPU one (lavapipe), found without opening
    /// a device (None: no adapter). Honours `WGPU_BACKEND` and `WGPU_ADAPTER_NAME` as `new` does.
    pub fn probe_cpu_adapter() -> Option<bool> {
        let adapter = pollster::block_on(best_adapter()).ok()?;
        Some(adapter.get_info().device_type == wgpu::DeviceType::Cpu)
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

impl Drop for GpuContext {
    fn drop(&mut self) {
        HEALTH.lock().unwrap_or_else(|e| e.into_inner()).retain(|(d, _)| d != &self.device);
    }
}
