//! The GPU context: an adapter must exist in CI (lavapipe); a missing one fails, never skips.

use georay::gpu::GpuContext;
use georay::Backend;

#[test]
fn adapter_exists_and_reports_its_limits() {
    let ctx = GpuContext::new().expect("a wgpu adapter is required for tests (install mesa-vulkan-drivers)");
    assert!(!ctx.adapter.name.is_empty());
    assert!(ctx.adapter.max_storage_buffer_binding_size >= 128 << 20, "{:?}", ctx.adapter);
    assert!(ctx.max_binding_bytes() <= ctx.adapter.max_buffer_size);
}

#[test]
fn resolve_respects_the_requested_backend() {
    assert!(GpuContext::resolve(Backend::Cpu).unwrap().is_none());
    assert!(GpuContext::resolve(Backend::Gpu).unwrap().is_some());
    // Auto picks the CPU twin on a CPU adapter (lavapipe), the GPU on a real one.
    let auto = GpuContext::resolve(Backend::Auto).unwrap();
    let real_gpu = !GpuContext::new().unwrap().is_cpu_adapter;
    assert_eq!(auto.is_some(), real_gpu);
}
