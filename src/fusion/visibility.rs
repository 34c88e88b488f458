//! One image's visibility and colour for projected points (depth test, mask, bilinear sample): the
//! `splat_depth` + `visibility_sample` kernels with device-resident maps, or their CPU twins.

use std::collections::BTreeMap;

use super::colorize_images::LoadedImage;
use super::depth_map::{check_splat_inputs, splat_params, splat_projected_cpu_bits, DepthTolerance};
use crate::camera::Camera;
use crate::cpu;
use crate::gpu::GpuContext;
use crate::kernels::project_points::ProjectedPoint;
use crate::kernels::splat_depth::SplatDepthPipeline;
use crate::kernels::splat_depth_index::{SplatDepthIndexPipeline, SplatIndexParams};
use crate::kernels::visibility_sample::{VisibilityParams, VisibilitySample, VisibilitySamplePipeline};
use crate::{Error, Result};

/// The GPU pipelines of per-image colour sampling (projection comes with the splat pipeline).
pub struct SamplingPipelines {
    /// Depth splat (and, through it, projection).
    pub splat: SplatDepthPipeline,
    /// Visibility test + bilinear sample.
    pub visibility: VisibilitySamplePipeline,
    /// The u64 depth|index splat, where the adapter has 64-bit atomic min (else the u32 splat runs).
    pub splat_index: Option<SplatDepthIndexPipeline>,
}

impl SamplingPipelines {
    /// Compile every kernel on `ctx`.
    pub fn new(ctx: &GpuContext) -> Result<Self> {
        let splat_index = match SplatDepthIndexPipeline::new(ctx) {
            Ok(p) => Some(p),
            Err(e) => {
                tracing::debug!(error = %e, "u64 depth|index splat unavailable; the u32 splat runs");
                None
            }
        };
        Ok(Self { splat: SplatDepthPipeline::new(ctx)?, visibility: VisibilitySamplePipeline::new(ctx)?, splat_index })
    }
}

/// Kernel parameters for `image` (the point count is set per dispatch).
pub fn visibility_params(image: &LoadedImage, tolerance: &DepthTolerance, depth_test: bool) -> VisibilityParams {
    VisibilityParams {
        width_px: image.width_px,
        height_px: image.height_px,
        tolerance_absolute_m: tolerance.absolute_m as f32,
        tolerance_relative: tolerance.relative as f32,
        gain: image.gain,
        depth_test: u32::from(depth_test),
        point_count: 0,
        depth_words_per_pixel: 1,
    }
}

/// Device copies of the decoded images in use: each uploaded once, dropped with its time window.
#[derive(Debug, Default)]
pub struct DeviceImages {
    buffers: BTreeMap<u32, wgpu::Buffer>,
}

impl DeviceImages {
    /// The device copy of image `id`, uploading `image` on first use.
    pub fn get_or_upload(
        &mut self,
        ctx: &GpuContext,
        pipelines: &SamplingPipelines,
        id: u32,
        image: &LoadedImage,
    ) -> Result<&wgpu::Buffer> {
        if let std::collections::btree_map::Entry::Vacant(slot) = self.buffers.entry(id) {
            slot.insert(pipelines.visibility.upload_map(ctx, "colour image", &image.rgba)?);
        }
        self.buffers.get(&id).ok_or_else(|| Error::Gpu(format!("image {id} upload lost")))
    }

    /// Drop the copies whose id is not in `keep` (sorted ascending).
    pub fn retain(&mut self, keep: &[u32]) {
        self.buffers.retain(|id, _| keep.binary_search(id).is_ok());
    }
}

/// Where [`sample_image`] runs: the GPU with the image's device copy, or the CPU twins.
#[derive(Clone, Copy)]
pub enum SamplingBackend<'a> {
    /// Kernels on `ctx`; `image` is the uploaded copy of the image being sampled.
    Gpu { ctx: &'a GpuContext, pipelines: &'a SamplingPipelines, image: &'a wgpu::Buffer },
    /// The CPU twins (separable splat, `cpu::visibility_sample`).
    Cpu,
}

/// Per-image sampling settings.
#[derive(Debug, Clone, Copy)]
pub struct SamplingOptions {
    /// Test against a depth map of `projected` (all of it: tested points and occluder context).
    pub depth_test: bool,
    /// Depth-map splat radius, pixels.
    pub splat_radius_px: u32,
    /// How far behind the depth map a point may lie.
    pub tolerance: DepthTolerance,
}

/// Test and sample the first `tested_len` points of `projected` (this camera's projections)
/// against `image`; the depth map, when tested, is splatted from all of `projected`. One
/// [`VisibilitySample`] per tested point, in order; GPU and CPU give the same codes and RGB within
/// f32 rounding.
pub fn sample_image(
    backend: SamplingBackend<'_>,
    camera: &Camera,
    image: &LoadedImage,
    projected: &[ProjectedPoint],
    tested_len: usize,
    options: &SamplingOptions,
) -> Result<Vec<VisibilitySample>> {
    if (image.width_px, image.height_px) != (camera.width_px, camera.height_px) || tested_len > projected.len() {
        return Err(Error::InvalidInput(format!(
            "image {}x{} px for a {}x{} px camera, {tested_len} of {} points tested",
            image.width_px,
            image.height_px,
            camera.width_px,
            camera.height_px,
            projected.len()
        )));
    }
    let mut params = visibility_params(image, &options.tolerance, options.depth_test);
    let tested = &projected[..tested_len];
    match backend {
        SamplingBackend::Gpu { ctx, pipelines, image: image_buffer } => {
            let depth = if options.depth_test {
                check_splat_inputs(camera, options.splat_radius_px)?;
                let splat = splat_params(camera, options.splat_radius_px);
                // The u64 depth|index map where the adapter has 64-bit atomics and it fits a binding:
                // its depth half equals the u32 map bit for bit (tests/integration/splat_depth_index_backends.rs).
                match &pipelines.splat_index {
                    Some(index) if index.fits(camera.width_px, camera.height_px) => {
                        let keyed = SplatIndexParams {
                            width_px: splat.width_px,
                            height_px: splat.height_px,
                            splat_radius_px: splat.splat_radius_px,
                            point_count: 0,
                            first_index: 0,
                            _pad: [0; 3],
                        };
                        params.depth_words_per_pixel = 2;
                        Some(index.splat_to_buffer(ctx, &keyed, projected)?)
                    }
                    _ => Some(pipelines.splat.splat_to_buffer(ctx, &splat, projected)?),
                }
            } else {
                None
            };
            pipelines.visibility.dispatch(ctx, &params, tested, depth.as_ref(), image_buffer)
        }
        SamplingBackend::Cpu => {
            let depth_bits = if options.depth_test {
                splat_projected_cpu_bits(camera, projected, options.splat_radius_px)?
            } else {
                Vec::new()
            };
            let unset = VisibilitySample { rgb: [f32::NAN; 3], status: u32::MAX };
            let mut samples = vec![unset; tested_len];
            cpu::visibility_sample::visibility_sample(&params, tested, &depth_bits, &image.rgba, &mut samples);
            Ok(samples)
        }
    }
}
