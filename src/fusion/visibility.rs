//! One image's visibility and colour for projected points (depth test, mask, bilinear sample): the
//! `splat_depth` + `visibility_sample` kernels with device-resident maps, or their CPU twins.

use std::collections::BTreeMap;

use super::colorize_images::LoadedImage;
use super::depth_map::{check_splat_inputs, sloped_splat_params, DepthTolerance};
use super::depth_map_separable::splat_separable_bits;
use crate::camera::Camera;
use crate::cpu;
use crate::gpu::GpuContext;
use crate::kernels::project_points::ProjectedPoint;
use crate::kernels::splat_depth::SplatDepthPipeline;
use crate::kernels::visibility_sample::{VisibilityParams, VisibilitySample, VisibilitySamplePipeline};
use crate::{Error, Result};

/// The GPU pipelines of per-image colour sampling (projection comes with the splat pipeline).
pub struct SamplingPipelines {
    /// Depth splat (and, through it, projection).
    pub splat: SplatDepthPipeline,
    /// Visibility test + bilinear sample.
    pub visibility: VisibilitySamplePipeline,
}

impl SamplingPipelines {
    /// Compile every kernel on `ctx`.
    pub fn new(ctx: &GpuContext) -> Result<Self> {
        Ok(Self { splat: SplatDepthPipeline::new(ctx)?, visibility: VisibilitySamplePipeline::new(ctx)? })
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

/// Where [`sample_view`] runs: the GPU with the image's device copy, or the CPU twins.
#[derive(Clone, Copy)]
pub enum SamplingBackend<'a> {
    /// Kernels on `ctx`; `image` is the uploaded copy of the image being sampled.
    Gpu { ctx: &'a GpuContext, pipelines: &'a SamplingPipelines, image: &'a wgpu::Buffer },
    /// The CPU twins (separable splat, `cpu::visibility_sample`).
    Cpu,
}

/// One image's depth map, where the sampling runs: a device buffer or the CPU twin's bits, both
/// `splat_depth`'s u32 depth bits (bit-identical for identical input).
#[derive(Debug)]
pub enum ViewDepth {
    /// On the device (read by `visibility_sample` in place).
    Gpu(wgpu::Buffer),
    /// Row-major depth bits ([`crate::kernels::splat_depth::EMPTY_DEPTH_BITS`] = no point).
    Cpu(Vec<u32>),
}

/// The depth map of `projected` (this camera's projections; any order: the splat is a minimum),
/// sloped by `depth_growth_per_px` ([`super::depth_map::depth_growth_per_px`]; 0 = flat).
pub fn splat_view_depth(
    backend: SamplingBackend<'_>,
    camera: &Camera,
    projected: &[ProjectedPoint],
    splat_radius_px: u32,
    depth_growth_per_px: f32,
) -> Result<ViewDepth> {
    check_splat_inputs(camera, splat_radius_px)?;
    let splat = sloped_splat_params(camera, splat_radius_px, depth_growth_per_px);
    match backend {
        SamplingBackend::Gpu { ctx, pipelines, .. } => {
            Ok(ViewDepth::Gpu(pipelines.splat.splat_to_buffer(ctx, &splat, projected)?))
        }
        SamplingBackend::Cpu => Ok(ViewDepth::Cpu(splat_separable_bits(&splat, projected))),
    }
}

/// Test and sample `tested` (this camera's projections) against `image` and, when given, its
/// depth map (None = no occlusion test). One [`VisibilitySample`] per point, in order; GPU and CPU
/// give the same codes and RGB within f32 rounding.
pub fn sample_view(
    backend: SamplingBackend<'_>,
    camera: &Camera,
    image: &LoadedImage,
    tested: &[ProjectedPoint],
    depth: Option<&ViewDepth>,
    tolerance: &DepthTolerance,
) -> Result<Vec<VisibilitySample>> {
    if (image.width_px, image.height_px) != (camera.width_px, camera.height_px) {
        return Err(Error::InvalidInput(format!(
            "image {}x{} px for a {}x{} px camera",
            image.width_px, image.height_px, camera.width_px, camera.height_px
        )));
    }
    let params = visibility_params(image, tolerance, depth.is_some());
    match (backend, depth) {
        (SamplingBackend::Gpu { ctx, pipelines, image: image_buffer }, Some(ViewDepth::Gpu(d))) => {
            pipelines.visibility.dispatch(ctx, &params, tested, Some(d), image_buffer)
        }
        (SamplingBackend::Gpu { ctx, pipelines, image: image_buffer }, None) => {
            pipelines.visibility.dispatch(ctx, &params, tested, None, image_buffer)
        }
        (SamplingBackend::Cpu, depth) => {
            let bits = match depth {
                Some(ViewDepth::Cpu(bits)) => bits.as_slice(),
                Some(ViewDepth::Gpu(_)) => return Err(Error::InvalidInput("device depth map for the CPU path".into())),
                None => &[],
            };
            let unset = VisibilitySample { rgb: [f32::NAN; 3], status: u32::MAX };
            let mut samples = vec![unset; tested.len()];
            cpu::visibility_sample::visibility_sample(&params, tested, bits, &image.rgba, &mut samples);
            Ok(samples)
        }
        (SamplingBackend::Gpu { .. }, Some(ViewDepth::Cpu(_))) => {
            Err(Error::InvalidInput("host depth map for the GPU path".into()))
        }
    }
}
