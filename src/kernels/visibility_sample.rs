//! `visibility_sample` pipeline: per projected point, depth test + mask + bilinear colour, chunked.

use bytemuck::{Pod, Zeroable};

use crate::gpu::{
    read_buffer, storage_buffer_from, storage_buffer_with_sentinel, uniform_buffer, ComputeKernel, GpuContext,
};
use crate::kernels::project_points::ProjectedPoint;
use crate::{Error, Result};

/// The kernel's WGSL.
pub const WGSL: &str = include_str!("../../shaders/visibility_sample.wgsl");

/// Uniform parameters. Keep in sync with shaders/visibility_sample.wgsl (VisibilityParams).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct VisibilityParams {
    /// Image (and depth map) width, pixels.
    pub width_px: u32,
    /// Image height, pixels.
    pub height_px: u32,
    /// Range-independent part of the occlusion tolerance, metres.
    pub tolerance_absolute_m: f32,
    /// Fraction of the point's depth added to the tolerance.
    pub tolerance_relative: f32,
    /// Exposure gain multiplied into the sampled colour (1 = none).
    pub gain: f32,
    /// 1 = test against the depth map, 0 = no occlusion test (the depth map is not read).
    pub depth_test: u32,
    /// Points in this dispatch (set per chunk).
    pub point_count: u32,
    /// 32-bit words per depth-map pixel: 1 = `splat_depth`'s u32 depth bits, 2 = `splat_depth_index`'s
    /// u64 keys, whose high (second, little-endian) word holds the depth bits.
    pub depth_words_per_pixel: u32,
}
const _: () = assert!(std::mem::size_of::<VisibilityParams>() == 32);

/// One output per point. Keep in sync with shaders/visibility_sample.wgsl (VisibilitySample:
/// r, g, b, status; `[f32; 3]` has the same 4-byte-aligned layout as three f32 fields).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct VisibilitySample {
    /// Bilinear colour times the gain, 0..255 per channel at gain 1; 0 unless `status` is VISIBLE.
    pub rgb: [f32; 3],
    /// One of the `STATUS_*` codes; u32::MAX = not written.
    pub status: u32,
}
const _: () = assert!(std::mem::size_of::<VisibilitySample>() == 16);

/// In the image, pixel usable, not behind the depth map: `rgb` is the colour.
pub const STATUS_VISIBLE: u32 = 0;
/// Projection code != 0 (or non-finite input, or nearest pixel outside the image).
pub const STATUS_NOT_IN_IMAGE: u32 = 1;
/// The nearest pixel is masked (alpha byte 0 in the uploaded image).
pub const STATUS_MASKED: u32 = 2;
/// Behind the depth map by more than the tolerance.
pub const STATUS_OCCLUDED: u32 = 3;

/// Pack an 8-bit RGB pixel and its mask flag as the kernel reads it: r | g << 8 | b << 16 | a << 24,
/// alpha 255 = usable, 0 = masked.
pub fn pack_rgba8(rgb: [u8; 3], usable: bool) -> u32 {
    let alpha: u32 = if usable { 0xFF } else { 0 };
    u32::from(rgb[0]) | u32::from(rgb[1]) << 8 | u32::from(rgb[2]) << 16 | alpha << 24
}

const WORKGROUP_SIZE: u32 = 256;
/// Input and output are both 16 bytes per point.
const BYTES_PER_POINT: u64 = std::mem::size_of::<VisibilitySample>() as u64;
const BYTES_PER_PIXEL: u64 = 4;

/// The compiled pipeline; one image and depth map per dispatch, any number of dispatches.
pub struct VisibilitySamplePipeline {
    kernel: ComputeKernel,
    /// Bound in place of the depth map when `depth_test` is 0 (never read).
    dummy_depth: wgpu::Buffer,
    max_points_per_dispatch: usize,
    max_binding_bytes: u64,
}

impl VisibilitySamplePipeline {
    /// Compile the kernel on `ctx`.
    pub fn new(ctx: &GpuContext) -> Result<Self> {
        let kernel = ComputeKernel::new(ctx, "visibility_sample", WGSL)?;
        let max_binding_bytes = ctx.max_binding_bytes();
        let max_points_per_dispatch = ctx.max_items_per_dispatch(BYTES_PER_POINT, WORKGROUP_SIZE);
        let dummy_depth = storage_buffer_with_sentinel(&ctx.device, "visibility_sample no depth", BYTES_PER_PIXEL);
        Ok(Self { kernel, dummy_depth, max_points_per_dispatch, max_binding_bytes })
    }

    /// Points per dispatch (bounded by the storage binding and workgroup-count limits).
    pub fn max_points_per_dispatch(&self) -> usize {
        self.max_points_per_dispatch
    }

    /// The same pipeline with smaller dispatches (at least 1, at most the hardware bound), so tests
    /// can cross chunk boundaries with few points.
    pub fn with_max_points_per_dispatch(mut self, points: usize) -> Self {
        self.max_points_per_dispatch = points.clamp(1, self.max_points_per_dispatch);
        self
    }

    /// Upload a `width_px * height_px` map (packed image pixels or depth bits) once, for any number
    /// of dispatches. It must fit one storage binding.
    pub fn upload_map(&self, ctx: &GpuContext, label: &str, words: &[u32]) -> Result<wgpu::Buffer> {
        let bytes = words.len() as u64 * BYTES_PER_PIXEL;
        if words.is_empty() || bytes > self.max_binding_bytes {
            return Err(Error::InvalidInput(format!(
                "{label}: {bytes} bytes; one binding holds 1..={} bytes",
                self.max_binding_bytes
            )));
        }
        Ok(storage_buffer_from(&ctx.device, label, words))
    }

    /// Test and sample `projected` against `depth_bits` (None when `params.depth_test` is 0) and
    /// `image_rgba` (from [`Self::upload_map`], both `width_px * height_px` words). Returns one
    /// [`VisibilitySample`] per point, in input order.
    pub fn dispatch(
        &self,
        ctx: &GpuContext,
        params: &VisibilityParams,
        projected: &[ProjectedPoint],
        depth_bits: Option<&wgpu::Buffer>,
        image_rgba: &wgpu::Buffer,
    ) -> Result<Vec<VisibilitySample>> {
        let map_bytes = u64::from(params.width_px) * u64::from(params.height_px) * BYTES_PER_PIXEL;
        let depth = match (params.depth_test != 0, depth_bits) {
            (true, Some(d)) if d.size() >= map_bytes => d,
            (false, _) => &self.dummy_depth,
            (true, d) => {
                return Err(Error::InvalidInput(format!(
                    "depth test needs a {map_bytes}-byte depth map, got {:?} bytes",
                    d.map(wgpu::Buffer::size)
                )))
            }
        };
        if map_bytes == 0 || image_rgba.size() < map_bytes {
            return Err(Error::InvalidInput(format!(
                "image {}x{} px needs {map_bytes} bytes, buffer has {}",
                params.width_px,
                params.height_px,
                image_rgba.size()
            )));
        }
        let mut out = Vec::with_capacity(projected.len());
        for chunk in projected.chunks(self.max_points_per_dispatch) {
            out.extend(self.dispatch_chunk(ctx, params, chunk, depth, image_rgba)?);
        }
        Ok(out)
    }

    /// [`Self::dispatch`] with host-side maps, uploaded for this call only (tests, one-off queries).
    pub fn dispatch_host_maps(
        &self,
        ctx: &GpuContext,
        params: &VisibilityParams,
        projected: &[ProjectedPoint],
        depth_bits: Option<&[u32]>,
        image_rgba: &[u32],
    ) -> Result<Vec<VisibilitySample>> {
        let depth = depth_bits.map(|d| self.upload_map(ctx, "visibility_sample depth", d)).transpose()?;
        let image = self.upload_map(ctx, "visibility_sample image", image_rgba)?;
        self.dispatch(ctx, params, projected, depth.as_ref(), &image)
    }

    fn dispatch_chunk(
        &self,
        ctx: &GpuContext,
        params: &VisibilityParams,
        chunk: &[ProjectedPoint],
        depth: &wgpu::Buffer,
        image_rgba: &wgpu::Buffer,
    ) -> Result<Vec<VisibilitySample>> {
        if chunk.is_empty() {
            return Ok(Vec::new());
        }
        let device = &ctx.device;
        let count = chunk.len() as u32;
        let chunk_params = VisibilityParams { point_count: count, ..*params };
        let uniform = uniform_buffer(device, "visibility_sample params", &chunk_params);
        let input = storage_buffer_from(device, "visibility_sample input", chunk);
        let output_bytes = u64::from(count) * BYTES_PER_POINT;
        let output = storage_buffer_with_sentinel(device, "visibility_sample output", output_bytes);
        let bind_group = self.kernel.bind(ctx, &[&uniform, &input, depth, image_rgba, &output]);
        self.kernel.dispatch(ctx, &bind_group, count.div_ceil(WORKGROUP_SIZE));
        let bytes = read_buffer(device, &ctx.queue, &output, output_bytes)?;
        Ok(bytemuck::pod_collect_to_vec(&bytes))
    }
}
