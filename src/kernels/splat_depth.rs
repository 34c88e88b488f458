//! `splat_depth` pipeline: projected points -> z-buffer of f32 depth bits via u32 atomicMin, chunked.

use bytemuck::{Pod, Zeroable};
use wgpu::util::DeviceExt;

use crate::gpu::{read_buffer, shader_source, storage_buffer_with_sentinel, GpuContext};
use crate::kernels::project_points::{ProjectPointsPipeline, ProjectedPoint};
use crate::{Error, Result};

/// Uniform parameters. Keep in sync with shaders/splat_depth.wgsl (SplatParams).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Pod, Zeroable)]
pub struct SplatParams {
    /// Depth map width, pixels.
    pub width_px: u32,
    /// Depth map height, pixels.
    pub height_px: u32,
    /// Each point covers the (2r+1)^2 square of pixels around its own pixel.
    pub splat_radius_px: u32,
    /// Points in this dispatch (set per chunk).
    pub point_count: u32,
}
const _: () = assert!(std::mem::size_of::<SplatParams>() == 16);

/// Depth bits of a pixel no point reached: the buffers' sentinel (a NaN pattern, above every
/// positive float, so atomicMin replaces it with any real depth).
pub const EMPTY_DEPTH_BITS: u32 = u32::MAX;

const WORKGROUP_SIZE: u32 = 256;
const INPUT_BYTES_PER_POINT: u64 = std::mem::size_of::<ProjectedPoint>() as u64;
const BYTES_PER_PIXEL: u64 = 4;

/// The compiled pipeline (with the `project_points` pipeline that feeds it); reusable for any
/// number of depth maps.
pub struct SplatDepthPipeline {
    pipeline: wgpu::ComputePipeline,
    project: ProjectPointsPipeline,
    layout: wgpu::BindGroupLayout,
    max_points_per_dispatch: usize,
    max_binding_bytes: u64,
}

impl SplatDepthPipeline {
    /// Compile the kernel on `ctx`.
    pub fn new(ctx: &GpuContext) -> Result<Self> {
        let source = shader_source("splat_depth").ok_or_else(|| Error::Gpu("splat_depth.wgsl missing".into()))?;
        let module = ctx.device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("splat_depth"),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        let pipeline = ctx.device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("splat_depth"),
            layout: None,
            module: &module,
            entry_point: Some("splat_depth"),
            compilation_options: Default::default(),
            cache: None,
        });
        let layout = pipeline.get_bind_group_layout(0);
        let max_binding_bytes = ctx.max_binding_bytes();
        let by_binding = max_binding_bytes / INPUT_BYTES_PER_POINT;
        let by_groups = u64::from(ctx.adapter.max_compute_workgroups_per_dimension) * u64::from(WORKGROUP_SIZE);
        let max_points_per_dispatch = by_binding.min(by_groups).min(1 << 22) as usize;
        let project = ProjectPointsPipeline::new(ctx)?;
        Ok(Self { pipeline, project, layout, max_points_per_dispatch, max_binding_bytes })
    }

    /// The projection pipeline compiled beside this one, for the points that feed the splat.
    pub fn project_pipeline(&self) -> &ProjectPointsPipeline {
        &self.project
    }

    /// Points per dispatch (bounded by the storage binding and workgroup-count limits).
    pub fn max_points_per_dispatch(&self) -> usize {
        self.max_points_per_dispatch
    }

    /// Splat `projected` into a `width_px * height_px` map (row-major) and return its depth bits;
    /// [`EMPTY_DEPTH_BITS`] where no point landed. The map stays on the device across chunks.
    pub fn dispatch(&self, ctx: &GpuContext, params: &SplatParams, projected: &[ProjectedPoint]) -> Result<Vec<u32>> {
        let map = self.splat_to_buffer(ctx, params, projected)?;
        let bytes = read_buffer(&ctx.device, &ctx.queue, &map, map.size())?;
        Ok(bytemuck::pod_collect_to_vec(&bytes))
    }

    /// [`Self::dispatch`] without the readback: the map stays on the device for the next kernel
    /// (`visibility_sample` reads it as plain u32 depth bits).
    pub fn splat_to_buffer(
        &self,
        ctx: &GpuContext,
        params: &SplatParams,
        projected: &[ProjectedPoint],
    ) -> Result<wgpu::Buffer> {
        let pixels = u64::from(params.width_px) * u64::from(params.height_px);
        let map_bytes = pixels * BYTES_PER_PIXEL;
        if pixels == 0 || map_bytes > self.max_binding_bytes {
            return Err(Error::InvalidInput(format!(
                "depth map {}x{} px needs {map_bytes} bytes; one binding holds 1..={} bytes",
                params.width_px, params.height_px, self.max_binding_bytes
            )));
        }
        let device = &ctx.device;
        let depth = storage_buffer_with_sentinel(device, "splat_depth map", map_bytes);
        for chunk in projected.chunks(self.max_points_per_dispatch.max(1)) {
            let count = chunk.len() as u32;
            let chunk_params = SplatParams { point_count: count, ..*params };
            let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("splat_depth params"),
                contents: bytemuck::bytes_of(&chunk_params),
                usage: wgpu::BufferUsages::UNIFORM,
            });
            let input = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("splat_depth input"),
                contents: bytemuck::cast_slice(chunk),
                usage: wgpu::BufferUsages::STORAGE,
            });
            let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("splat_depth"),
                layout: &self.layout,
                entries: &[
                    wgpu::BindGroupEntry { binding: 0, resource: uniform.as_entire_binding() },
                    wgpu::BindGroupEntry { binding: 1, resource: input.as_entire_binding() },
                    wgpu::BindGroupEntry { binding: 2, resource: depth.as_entire_binding() },
                ],
            });
            let mut encoder =
                device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("splat_depth") });
            {
                let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("splat_depth"),
                    timestamp_writes: None,
                });
                pass.set_pipeline(&self.pipeline);
                pass.set_bind_group(0, &bind_group, &[]);
                pass.dispatch_workgroups(count.div_ceil(WORKGROUP_SIZE), 1, 1);
            }
            ctx.queue.submit([encoder.finish()]);
        }
        Ok(depth)
    }
}
