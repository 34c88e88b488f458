//! The GPU context: an adapter must exist in CI (lavapipe); a missing one fails, never skips. A
//! requested backend resolves against one device; a broken shader is an error, not a panic.

use georay::gpu::{Compute, ComputeKernel, GpuContext, ProcessDevice, ResolvedBackend};
use georay::{Backend, Error};

#[test]
fn adapter_exists_and_reports_its_limits() {
    let ctx = GpuContext::new().expect("a wgpu adapter is required for tests (install mesa-vulkan-drivers)");
    assert!(!ctx.adapter.name.is_empty());
    assert!(ctx.adapter.max_storage_buffer_binding_size >= 128 << 20, "{:?}", ctx.adapter);
    assert!(ctx.max_binding_bytes() <= ctx.adapter.max_buffer_size);
}

/// Jobs that never draw (colorize): `Auto` on a CPU adapter computes on the CPU twins and opens
/// no device; on a real GPU it opens one and computes there.
#[test]
fn resolve_compute_opens_no_device_on_a_cpu_adapter() {
    let ctx = GpuContext::new().expect("a wgpu adapter is required for tests (install mesa-vulkan-drivers)");
    assert_eq!(GpuContext::probe_cpu_adapter(), Some(ctx.is_cpu_adapter), "the probe finds the adapter new() opens");
    let device = ProcessDevice::new();
    let auto = device.resolve_compute(Backend::Auto).unwrap();
    let want = if ctx.is_cpu_adapter { Compute::Cpu } else { Compute::Gpu };
    assert_eq!(auto.compute(), want, "{auto:?}");
    assert_eq!(device.opened().is_some(), !ctx.is_cpu_adapter, "{auto:?}");
    let cpu = device.resolve_compute(Backend::Cpu).unwrap();
    assert_eq!(cpu.compute(), Compute::Cpu);
}

#[test]
fn resolve_respects_the_requested_backend_and_opens_the_device_only_when_asked() {
    let ctx = GpuContext::new().expect("a wgpu adapter is required for tests (install mesa-vulkan-drivers)");
    let mut opened = 0;
    let cpu = ResolvedBackend::resolve(Backend::Cpu, || {
        opened += 1;
        Ok(&ctx)
    })
    .unwrap();
    assert_eq!((cpu.compute(), opened), (Compute::Cpu, 0), "cpu never opens the device");
    assert!(cpu.device().is_none() && cpu.kernel_device().is_none());

    let gpu = ResolvedBackend::resolve(Backend::Gpu, || Ok(&ctx)).unwrap();
    assert_eq!(gpu.compute(), Compute::Gpu);
    assert!(gpu.kernel_device().is_some_and(|d| std::ptr::eq(d, &ctx)));

    // Auto computes on the CPU twin on a CPU adapter (lavapipe), on the GPU on a real one, and
    // keeps the device it opened for drawing either way.
    let auto = ResolvedBackend::resolve(Backend::Auto, || Ok(&ctx)).unwrap();
    let want = if ctx.is_cpu_adapter { Compute::Cpu } else { Compute::Gpu };
    assert_eq!(auto.compute(), want, "{auto:?}");
    assert!(auto.device().is_some_and(|d| std::ptr::eq(d, &ctx)), "{auto:?}");
    assert_eq!(auto.kernel_device().is_some(), !ctx.is_cpu_adapter, "{auto:?}");
}

#[test]
fn resolve_without_a_device_fails_for_gpu_and_falls_back_for_auto() {
    let missing = || Err(Error::NoAdapter("none in this test".into()));
    assert!(matches!(ResolvedBackend::resolve(Backend::Gpu, missing), Err(Error::NoAdapter(_))));
    let auto = ResolvedBackend::resolve(Backend::Auto, missing).unwrap();
    assert_eq!(auto.compute(), Compute::Cpu);
    assert!(auto.device().is_none());
}

#[test]
fn compute_kernel_with_an_invalid_shader_returns_a_gpu_error_not_a_panic() {
    let ctx = GpuContext::new().expect("a wgpu adapter is required for tests (install mesa-vulkan-drivers)");
    // Parses, but fails validation: a u32 stored into an f32 array.
    let wgsl = "@group(0) @binding(0) var<storage, read_write> out: array<f32>;\n\
                @compute @workgroup_size(64) fn broken(@builtin(global_invocation_id) id: vec3<u32>) {\n\
                    out[id.x] = id.x;\n\
                }\n";
    match ComputeKernel::new(&ctx, "broken", wgsl) {
        Err(Error::Gpu(message)) => assert!(message.contains("broken"), "names the kernel: {message}"),
        Err(other) => panic!("expected Error::Gpu, got {other}"),
        Ok(_) => panic!("an invalid shader compiled"),
    }
    // Not even WGSL.
    assert!(matches!(ComputeKernel::new(&ctx, "garbage", "fn ("), Err(Error::Gpu(_))));
}
