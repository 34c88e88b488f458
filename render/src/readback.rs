//! Texture readback with rows padded to `COPY_BYTES_PER_ROW_ALIGNMENT`, then unpadded.

use crate::{Error, Result};

/// A staging buffer that a texture is copied into, rows padded to 256 bytes.
pub(crate) struct Readback {
    buffer: wgpu::Buffer,
    width: u32,
    height: u32,
    padded_bytes_per_row: u32,
}

/// Bytes per row rounded up to `COPY_BYTES_PER_ROW_ALIGNMENT`.
pub(crate) fn padded_bytes_per_row(width: u32, bytes_per_pixel: u32) -> u32 {
    let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    (width * bytes_per_pixel).div_ceil(align) * align
}

impl Readback {
    /// Records a copy of `aspect` of `texture` (4 bytes per pixel) into a new staging buffer.
    pub(crate) fn record(
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        texture: &wgpu::Texture,
        aspect: wgpu::TextureAspect,
    ) -> Self {
        let (width, height) = (texture.width(), texture.height());
        let padded_bytes_per_row = padded_bytes_per_row(width, 4);
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("georay-render readback"),
            size: u64::from(padded_bytes_per_row) * u64::from(height),
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo { texture, mip_level: 0, origin: wgpu::Origin3d::ZERO, aspect },
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded_bytes_per_row),
                    rows_per_image: Some(height),
                },
            },
            wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
        );
        Self { buffer, width, height, padded_bytes_per_row }
    }

    /// Waits for the copy (after the encoder was submitted) and returns the rows, unpadded.
    pub(crate) fn read(self, device: &wgpu::Device) -> Result<Vec<u8>> {
        let (sender, receiver) = std::sync::mpsc::channel();
        self.buffer.slice(..).map_async(wgpu::MapMode::Read, move |r| {
            // The receiver is gone only when read() already returned (a poll error); nobody waits.
            let _ = sender.send(r);
        });
        device
            .poll(wgpu::PollType::Wait { submission_index: None, timeout: None })
            .map_err(|e| Error::Gpu(format!("poll: {e}")))?;
        receiver
            .recv()
            .map_err(|e| Error::Gpu(format!("map callback lost: {e}")))?
            .map_err(|e| Error::Gpu(format!("map_async: {e}")))?;
        let row_bytes = self.width as usize * 4;
        let mut out = Vec::with_capacity(row_bytes * self.height as usize);
        {
            let mapped =
                self.buffer.slice(..).get_mapped_range().map_err(|e| Error::Gpu(format!("get_mapped_range: {e}")))?;
            for row in mapped.chunks_exact(self.padded_bytes_per_row as usize) {
                out.extend_from_slice(&row[..row_bytes]);
            }
        }
        self.buffer.unmap();
        Ok(out)
    }
}
