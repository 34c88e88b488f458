//! One render: pack points chunk by chunk, draw with depth test, optional eye-dome pass, read back.

use glam::Vec4;

use crate::colormap::inv_range;
use crate::image::{DepthImage, RgbaImage};
use crate::pod::{EdlUniforms, PointInstance, PointUniforms, COLOR_MODE_RGB, COLOR_MODE_SCALAR, COLOR_MODE_UNIFORM};
use crate::readback::{padded_bytes_per_row, Readback};
use crate::renderer::{PointCloudRenderer, COLOR_FORMAT, DEPTH_FORMAT};
use crate::scene::{PointColors, PointScene, View};
use crate::{ColorMap, Error, Result};

/// A rendered frame: the colour image and the depth of the nearest point per pixel.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// The picture.
    pub color: RgbaImage,
    /// Metres along the view direction; `f32::INFINITY` where no point landed.
    pub depth: DepthImage,
}

impl PointCloudRenderer {
    /// Renders `scene` as seen by `view` into an RGBA image. Same inputs, same bytes.
    pub fn render(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &PointScene,
        view: &View,
    ) -> Result<RgbaImage> {
        self.render_inner(device, queue, scene, view, false).map(|(color, _)| color)
    }

    /// Renders like [`Self::render`] and also reads the depth buffer back, linearised to metres.
    pub fn render_frame(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &PointScene,
        view: &View,
    ) -> Result<Frame> {
        let (color, depth) = self.render_inner(device, queue, scene, view, true)?;
        let depth = depth.ok_or_else(|| Error::Gpu("depth readback missing".into()))?;
        Ok(Frame { color, depth })
    }

    fn render_inner(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &PointScene,
        view: &View,
        want_depth: bool,
    ) -> Result<(RgbaImage, Option<DepthImage>)> {
        check_inputs(scene, view, self.max_texture_dimension, self.max_buffer_size)?;
        let size = wgpu::Extent3d { width: view.width_px, height: view.height_px, depth_or_array_layers: 1 };
        let target = |label, format, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size,
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let attach = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC;
        let sampled = wgpu::TextureUsages::TEXTURE_BINDING;
        let output = target("georay-render colour", COLOR_FORMAT, attach);
        let depth = target("georay-render depth", DEPTH_FORMAT, attach | sampled);
        let lit = view.eye_dome.map(|_| target("georay-render unlit colour", COLOR_FORMAT, attach | sampled));
        let points_target = lit.as_ref().unwrap_or(&output);
        let points_view = points_target.create_view(&Default::default());
        let depth_view = depth.create_view(&Default::default());

        let uniforms = point_uniforms(scene, view);
        let point_buffer = uniform_buffer(device, queue, bytemuck::bytes_of(&uniforms));
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("points"),
            layout: &self.points_layout,
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: point_buffer.as_entire_binding() }],
        });
        let chunk = self.max_points_per_chunk.min(scene.positions.len()).max(1);
        let instance_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("georay-render points"),
            size: (chunk * std::mem::size_of::<PointInstance>()) as u64,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bg = view.background.map(|c| f64::from(c) / 255.0);
        let clear = wgpu::Color { r: bg[0], g: bg[1], b: bg[2], a: bg[3] };
        let mut packed = Vec::with_capacity(chunk);
        let mut first = true;
        let mut start = 0;
        // One pass per chunk, submitted before the reused instance buffer is overwritten; at
        // least one pass so that an empty scene still clears.
        while first || start < scene.positions.len() {
            let end = (start + chunk).min(scene.positions.len());
            pack(scene, start..end, &mut packed);
            if !packed.is_empty() {
                queue.write_buffer(&instance_buffer, 0, bytemuck::cast_slice(&packed));
            }
            let mut encoder = device.create_command_encoder(&Default::default());
            {
                let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("points"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: &points_view,
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: if first { wgpu::LoadOp::Clear(clear) } else { wgpu::LoadOp::Load },
                            store: wgpu::StoreOp::Store,
                        },
                    })],
                    depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                        view: &depth_view,
                        depth_ops: Some(wgpu::Operations {
                            load: if first { wgpu::LoadOp::Clear(1.0) } else { wgpu::LoadOp::Load },
                            store: wgpu::StoreOp::Store,
                        }),
                        stencil_ops: None,
                    }),
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                });
                if !packed.is_empty() {
                    pass.set_pipeline(&self.points_pipeline);
                    pass.set_bind_group(0, &bind_group, &[]);
                    pass.set_vertex_buffer(0, instance_buffer.slice(..));
                    pass.draw(0..6, 0..packed.len() as u32);
                }
            }
            queue.submit([encoder.finish()]);
            first = false;
            start = end;
        }

        let mut encoder = device.create_command_encoder(&Default::default());
        if let (Some(lit), Some(edl)) = (&lit, view.eye_dome) {
            let edl_uniforms = EdlUniforms {
                view_from_clip: view.clip_from_view.inverse().to_cols_array_2d(),
                strength: edl.strength,
                radius_px: edl.radius_px,
                _pad: [0.0; 2],
            };
            let edl_buffer = uniform_buffer(device, queue, bytemuck::bytes_of(&edl_uniforms));
            let lit_view = lit.create_view(&Default::default());
            let depth_only = depth.create_view(&wgpu::TextureViewDescriptor {
                aspect: wgpu::TextureAspect::DepthOnly,
                ..Default::default()
            });
            let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("edl"),
                layout: &self.edl_layout,
                entries: &[
                    wgpu::BindGroupEntry { binding: 0, resource: edl_buffer.as_entire_binding() },
                    wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(&lit_view) },
                    wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::TextureView(&depth_only) },
                ],
            });
            let output_view = output.create_view(&Default::default());
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("edl"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &output_view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations { load: wgpu::LoadOp::Clear(clear), store: wgpu::StoreOp::Store },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.edl_pipeline);
            pass.set_bind_group(0, &bind_group, &[]);
            pass.draw(0..3, 0..1);
        }
        let color_readback = Readback::record(device, &mut encoder, &output, wgpu::TextureAspect::All);
        let depth_readback =
            want_depth.then(|| Readback::record(device, &mut encoder, &depth, wgpu::TextureAspect::DepthOnly));
        queue.submit([encoder.finish()]);
        let color = RgbaImage::from_rgba(view.width_px, view.height_px, color_readback.read(device)?)?;
        let depth = match depth_readback {
            Some(r) => Some(linear_depth(view, &r.read(device)?)),
            None => None,
        };
        Ok((color, depth))
    }
}

fn check_inputs(scene: &PointScene, view: &View, max_dim: u32, max_buffer_size: u64) -> Result<()> {
    let (w, h) = (view.width_px, view.height_px);
    if w == 0 || h == 0 || w > max_dim || h > max_dim {
        return Err(Error::InvalidInput(format!("image {w} x {h} px: each side must be in 1..={max_dim}")));
    }
    let readback_bytes = u64::from(padded_bytes_per_row(w, 4)) * u64::from(h);
    if readback_bytes > max_buffer_size {
        return Err(Error::InvalidInput(format!(
            "image {w} x {h} px needs a {readback_bytes}-byte readback buffer, over the device's {max_buffer_size}"
        )));
    }
    if !(view.point_size_px > 0.0 && view.point_size_px.is_finite()) {
        return Err(Error::InvalidInput(format!("point size {} px must be positive", view.point_size_px)));
    }
    let n = scene.positions.len();
    let colors_len = match scene.colors {
        PointColors::Uniform(_) => n,
        PointColors::Rgb(c) => c.len(),
        PointColors::Scalar { values, .. } => values.len(),
    };
    if colors_len != n {
        return Err(Error::InvalidInput(format!("{n} positions but {colors_len} colours or values")));
    }
    Ok(())
}

fn uniform_buffer(device: &wgpu::Device, queue: &wgpu::Queue, bytes: &[u8]) -> wgpu::Buffer {
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("georay-render uniforms"),
        size: bytes.len() as u64,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    queue.write_buffer(&buffer, 0, bytes);
    buffer
}

fn point_uniforms(scene: &PointScene, view: &View) -> PointUniforms {
    let (mode, color, min, inv, map) = match scene.colors {
        PointColors::Uniform(c) => (COLOR_MODE_UNIFORM, c, 0.0, 0.0, ColorMap::Gray),
        PointColors::Rgb(_) => (COLOR_MODE_RGB, [0; 4], 0.0, 0.0, ColorMap::Gray),
        PointColors::Scalar { map, min, max, .. } => (COLOR_MODE_SCALAR, [0; 4], min, inv_range(min, max), map),
    };
    PointUniforms {
        clip_from_world: view.clip_from_world().to_cols_array_2d(),
        viewport_px: [view.width_px as f32, view.height_px as f32],
        point_size_px: view.point_size_px,
        color_mode: mode,
        scalar_min: min,
        scalar_inv_range: inv,
        round_points: u32::from(view.round_points),
        _pad: 0,
        uniform_color: color.map(|c| f32::from(c) / 255.0),
        lut: map.lut_rgba_f32(),
    }
}

/// Packs the points of `range` into `out`, skipping non-finite positions and NaN scalars.
fn pack(scene: &PointScene, range: std::ops::Range<usize>, out: &mut Vec<PointInstance>) {
    out.clear();
    for i in range {
        let position = scene.positions[i];
        if !position.iter().all(|c| c.is_finite()) {
            continue;
        }
        let value = match scene.colors {
            PointColors::Uniform(_) => 0,
            PointColors::Rgb(c) => {
                let [r, g, b] = c[i];
                u32::from_le_bytes([r, g, b, 255])
            }
            PointColors::Scalar { values, .. } => {
                if values[i].is_nan() {
                    continue;
                }
                values[i].to_bits()
            }
        };
        out.push(PointInstance { position, value });
    }
}

/// Depth-buffer bytes (f32 in [0, 1]) to metres along the view direction.
fn linear_depth(view: &View, bytes: &[u8]) -> DepthImage {
    let view_from_clip = view.clip_from_view.inverse();
    let depth_m = bytes
        .chunks_exact(4)
        .map(|b| {
            let d = f32::from_le_bytes([b[0], b[1], b[2], b[3]]);
            if d >= 1.0 {
                return f32::INFINITY;
            }
            let p = view_from_clip * Vec4::new(0.0, 0.0, d, 1.0);
            -p.z / p.w
        })
        .collect();
    DepthImage { width: view.width_px, height: view.height_px, depth_m }
}
