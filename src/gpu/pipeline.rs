//! ComputeKernel: one WGSL entry point compiled from its source, bound and dispatched.

use super::GpuContext;
use crate::{Error, Result};

/// A compiled compute pipeline (layout derived from the shader) and its bind group layout 0.
pub struct ComputeKernel {
    /// Kernel name = file stem = entry point; also every label.
    name: &'static str,
    /// The pipeline.
    pub pipeline: wgpu::ComputePipeline,
    /// Bind group layout 0, as the shader declares it.
    pub layout: wgpu::BindGroupLayout,
}

impl ComputeKernel {
    /// Compile `wgsl`, entry point `name`. Shader and pipeline validation errors are caught by an
    /// error scope and returned as [`Error::Gpu`] (wgpu would otherwise panic in its uncaptured-error
    /// handler).
    pub fn new(ctx: &GpuContext, name: &'static str, wgsl: &str) -> Result<Self> {
        let scope = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = ctx.device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(name),
            source: wgpu::ShaderSource::Wgsl(wgsl.into()),
        });
        let pipeline = ctx.device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(name),
            layout: None,
            module: &module,
            entry_point: Some(name),
            compilation_options: Default::default(),
            cache: None,
        });
        let layout = pipeline.get_bind_group_layout(0);
        if let Some(error) = pollster::block_on(scope.pop()) {
            return Err(Error::Gpu(format!("kernel {name}: {error}")));
        }
        Ok(Self { name, pipeline, layout })
    }

    /// A bind group with `buffers[i]`, whole, at binding `i`.
    pub fn bind(&self, ctx: &GpuContext, buffers: &[&wgpu::Buffer]) -> wgpu::BindGroup {
        let entries: Vec<wgpu::BindGroupEntry> = (0u32..)
            .zip(buffers)
            .map(|(binding, b)| wgpu::BindGroupEntry { binding, resource: b.as_entire_binding() })
            .collect();
        ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(self.name),
            layout: &self.layout,
            entries: &entries,
        })
    }

    /// Submit one dispatch of `workgroups_x` x 1 x 1 workgroups with `bind_group` at group 0.
    pub fn dispatch(&self, ctx: &GpuContext, bind_group: &wgpu::BindGroup, workgroups_x: u32) {
        let mut encoder = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some(self.name) });
        {
            let mut pass = encoder
                .begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some(self.name), timestamp_writes: None });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, bind_group, &[]);
            pass.dispatch_workgroups(workgroups_x, 1, 1);
        }
        ctx.queue.submit([encoder.finish()]);
    }
}
