//! PointCloudRenderer: pipelines made once per device; each render draws into fresh targets.

use crate::pod::{EdlUniforms, PointInstance, PointUniforms};

/// Colour target format (also of the returned image).
pub(crate) const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// Depth target format.
pub(crate) const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Default cap on one instance buffer, bytes (further capped by the device's max_buffer_size).
const DEFAULT_MAX_CHUNK_BYTES: u64 = 64 << 20;

/// Draws point clouds off-screen. Takes the caller's device and queue; holds only pipelines.
pub struct PointCloudRenderer {
    pub(crate) points_pipeline: wgpu::RenderPipeline,
    pub(crate) points_layout: wgpu::BindGroupLayout,
    pub(crate) edl_pipeline: wgpu::RenderPipeline,
    pub(crate) edl_layout: wgpu::BindGroupLayout,
    pub(crate) max_points_per_chunk: usize,
    pub(crate) max_texture_dimension: u32,
    pub(crate) max_buffer_size: u64,
}

impl PointCloudRenderer {
    /// Builds the pipelines on `device`.
    pub fn new(device: &wgpu::Device) -> Self {
        let limits = device.limits();
        let chunk_bytes = DEFAULT_MAX_CHUNK_BYTES.min(limits.max_buffer_size);
        let max_points_per_chunk = (chunk_bytes / std::mem::size_of::<PointInstance>() as u64).max(1) as usize;
        let (points_pipeline, points_layout) = points_pipeline(device);
        let (edl_pipeline, edl_layout) = edl_pipeline(device);
        Self {
            points_pipeline,
            points_layout,
            edl_pipeline,
            edl_layout,
            max_points_per_chunk,
            max_texture_dimension: limits.max_texture_dimension_2d,
            max_buffer_size: limits.max_buffer_size,
        }
    }

    /// Caps the points uploaded per draw (the instance buffer is reused between draws); the
    /// default keeps one buffer under both 64 MiB and the device's max_buffer_size.
    pub fn with_max_points_per_chunk(mut self, points: usize) -> Self {
        self.max_points_per_chunk = points.clamp(1, self.max_points_per_chunk);
        self
    }

    /// Points uploaded per draw.
    pub fn max_points_per_chunk(&self) -> usize {
        self.max_points_per_chunk
    }
}

fn uniform_entry(binding: u32, visibility: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

fn points_pipeline(device: &wgpu::Device) -> (wgpu::RenderPipeline, wgpu::BindGroupLayout) {
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("points.wgsl"),
        source: wgpu::ShaderSource::Wgsl(include_str!("../shaders/points.wgsl").into()),
    });
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("points"),
        entries: &[uniform_entry(0, wgpu::ShaderStages::VERTEX_FRAGMENT)],
    });
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("points"),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Uint32];
    let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("points"),
        layout: Some(&pipeline_layout),
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<PointInstance>() as u64,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: &attributes,
            })],
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: Some(wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::Less),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("fs_main"),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: COLOR_FORMAT,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    });
    const _: () = assert!(std::mem::size_of::<PointUniforms>() % 16 == 0);
    (pipeline, layout)
}

fn edl_pipeline(device: &wgpu::Device) -> (wgpu::RenderPipeline, wgpu::BindGroupLayout) {
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("edl.wgsl"),
        source: wgpu::ShaderSource::Wgsl(include_str!("../shaders/edl.wgsl").into()),
    });
    let texture_entry = |binding, sample_type| wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture {
            sample_type,
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    };
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("edl"),
        entries: &[
            uniform_entry(0, wgpu::ShaderStages::FRAGMENT),
            texture_entry(1, wgpu::TextureSampleType::Float { filterable: false }),
            texture_entry(2, wgpu::TextureSampleType::Depth),
        ],
    });
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("edl"),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("edl"),
        layout: Some(&pipeline_layout),
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: None,
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("fs_main"),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: COLOR_FORMAT,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    });
    const _: () = assert!(std::mem::size_of::<EdlUniforms>() % 16 == 0);
    (pipeline, layout)
}
