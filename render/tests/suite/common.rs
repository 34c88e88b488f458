//! The shared device (made like georay's GpuContext) and golden-image helpers.

use std::path::PathBuf;
use std::sync::OnceLock;

use georay_render::{PointCloudRenderer, RgbaImage};

/// Device, queue and a renderer, made once per test binary.
pub struct Gpu {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub renderer: PointCloudRenderer,
}

/// The shared device; panics (fails the test) when no adapter exists.
pub fn gpu() -> &'static Gpu {
    static GPU: OnceLock<Gpu> = OnceLock::new();
    GPU.get_or_init(|| {
        pollster::block_on(async {
            let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
            let adapter = instance
                .request_adapter(&wgpu::RequestAdapterOptions {
                    power_preference: wgpu::PowerPreference::HighPerformance,
                    ..Default::default()
                })
                .await
                .unwrap_or_else(|e| {
                    panic!("no wgpu adapter ({e}); install mesa-vulkan-drivers (lavapipe): GPU tests never skip")
                });
            let (device, queue) = adapter
                .request_device(&wgpu::DeviceDescriptor {
                    label: Some("georay-render tests"),
                    required_features: wgpu::Features::empty(),
                    required_limits: adapter.limits(),
                    experimental_features: wgpu::ExperimentalFeatures::disabled(),
                    memory_hints: wgpu::MemoryHints::Performance,
                    trace: wgpu::Trace::Off,
                })
                .await
                .expect("request_device");
            let renderer = PointCloudRenderer::new(&device);
            Gpu { device, queue, renderer }
        })
    })
}

/// Largest mean absolute difference per channel byte accepted against a golden image.
pub const GOLDEN_MEAN_ABS_DIFF_MAX: f64 = 1.0;

/// Compares `image` with render/tests/golden/<name>.png; with GEORAY_RENDER_BLESS=1 writes it
/// instead (then look at it before committing).
pub fn check_golden(name: &str, image: &RgbaImage) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden").join(format!("{name}.png"));
    if std::env::var("GEORAY_RENDER_BLESS").is_ok_and(|v| v == "1") {
        georay_render::write_png(&path, image).expect("write golden");
        return;
    }
    let golden = image::open(&path)
        .unwrap_or_else(|e| panic!("{}: {e} (run with GEORAY_RENDER_BLESS=1 to create it)", path.display()))
        .to_rgba8();
    let golden = RgbaImage::from_rgba(golden.width(), golden.height(), golden.into_raw()).expect("golden size");
    let diff = image.mean_abs_diff(&golden).unwrap_or_else(|| {
        panic!("{name}: size {}x{} differs from golden {}x{}", image.width, image.height, golden.width, golden.height)
    });
    assert!(
        diff <= GOLDEN_MEAN_ABS_DIFF_MAX,
        "{name}: mean abs difference {diff:.3} > {GOLDEN_MEAN_ABS_DIFF_MAX} against {}",
        path.display()
    );
}

/// Pixels whose colour differs from `background`.
pub fn ink_pixels(image: &RgbaImage, background: [u8; 4]) -> Vec<(u32, u32)> {
    let mut out = Vec::new();
    for y in 0..image.height {
        for x in 0..image.width {
            if image.pixel(x, y) != Some(background) {
                out.push((x, y));
            }
        }
    }
    out
}
