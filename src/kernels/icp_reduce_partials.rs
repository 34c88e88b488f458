//! `icp_reduce_partials` pipeline: one workgroup sums `icp_reduce`'s per-block partials in a fixed order.

use bytemuck::{Pod, Zeroable};
use wgpu::util::DeviceExt;

use crate::gpu::{shader_source, GpuContext};
use crate::{Error, Result};

/// The kernel's WGSL: the shared sums tree, then `icp_reduce_partials.wgsl`.
pub const WGSL: &str = concat!(
    include_str!("../../shaders/shared/icp_sums_tree.wgsl"),
    include_str!("../../shaders/icp_reduce_partials.wgsl")
);

/// Uniform parameters. Keep in sync with shaders/icp_reduce_partials.wgsl (PartialsParams).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Pod, Zeroable)]
pub struct PartialsParams {
    /// Partials to sum (one per block of `SUMS_LANES` source points).
    pub partial_count: u32,
    pub pad: [u32; 3],
}
const _: () = assert!(std::mem::size_of::<PartialsParams>() == 16);

/// The compiled pipeline; its bind groups are made once per resident cloud.
pub struct IcpReducePartialsPipeline {
    pipeline: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
}

impl IcpReducePartialsPipeline {
    /// Compile the kernel on `ctx`.
    pub fn new(ctx: &GpuContext) -> Result<Self> {
        let source = shader_source("icp_reduce_partials")
            .ok_or_else(|| Error::Gpu("icp_reduce_partials.wgsl missing".into()))?;
        let module = ctx.device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("icp_reduce_partials"),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        let pipeline = ctx.device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("icp_reduce_partials"),
            layout: None,
            module: &module,
            entry_point: Some("icp_reduce_partials"),
            compilation_options: Default::default(),
            cache: None,
        });
        let layout = pipeline.get_bind_group_layout(0);
        Ok(Self { pipeline, layout })
    }

    /// The bind group summing `partial_count` partials of `partials` into `sums`.
    pub fn bind(
        &self,
        ctx: &GpuContext,
        partials: &wgpu::Buffer,
        partial_count: u32,
        sums: &wgpu::Buffer,
    ) -> wgpu::BindGroup {
        let params = PartialsParams { partial_count, pad: [0; 3] };
        let uniform = ctx.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("icp_reduce_partials params"),
            contents: bytemuck::bytes_of(&params),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("icp_reduce_partials"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: uniform.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: partials.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 2, resource: sums.as_entire_binding() },
            ],
        })
    }

    /// Record the single-workgroup dispatch into `pass`.
    pub fn encode(&self, pass: &mut wgpu::ComputePass<'_>, bind_group: &wgpu::BindGroup) {
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, bind_group, &[]);
        pass.dispatch_workgroups(1, 1, 1);
    }
}
