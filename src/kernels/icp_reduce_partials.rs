//! `icp_reduce_partials` pipeline: one workgroup sums `icp_reduce`'s per-block partials in a fixed order.

use bytemuck::{Pod, Zeroable};

use crate::gpu::{uniform_buffer, ComputeKernel, GpuContext};
use crate::Result;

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
    kernel: ComputeKernel,
}

impl IcpReducePartialsPipeline {
    /// Compile the kernel on `ctx`.
    pub fn new(ctx: &GpuContext) -> Result<Self> {
        Ok(Self { kernel: ComputeKernel::new(ctx, "icp_reduce_partials", WGSL)? })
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
        let uniform = uniform_buffer(&ctx.device, "icp_reduce_partials params", &params);
        self.kernel.bind(ctx, &[&uniform, partials, sums])
    }

    /// Record the single-workgroup dispatch into `pass`.
    pub fn encode(&self, pass: &mut wgpu::ComputePass<'_>, bind_group: &wgpu::BindGroup) {
        pass.set_pipeline(&self.kernel.pipeline);
        pass.set_bind_group(0, bind_group, &[]);
        pass.dispatch_workgroups(1, 1, 1);
    }
}
