//! Buffer helpers: uniforms and inputs from host data, sentinel-filled storage outputs, blocking readback.

use crate::{Error, Result};

/// Byte every output buffer is pre-filled with, so "not written" (u32::MAX, f32 NaN) differs from 0.
pub const SENTINEL_BYTE: u8 = 0xFF;

/// A buffer created mapped and filled with `contents` (wgpu's `create_buffer_init`, which panics
/// when the device is lost). On a lost device the buffer is left invalid: the failure surfaces, as
/// an error saying the device was lost, at the job's next readback.
fn buffer_init(device: &wgpu::Device, label: &str, contents: &[u8], usage: wgpu::BufferUsages) -> wgpu::Buffer {
    // Mapped buffers must be a non-zero multiple of COPY_BUFFER_ALIGNMENT.
    let align = wgpu::COPY_BUFFER_ALIGNMENT;
    let size = (contents.len() as u64).div_ceil(align).max(1) * align;
    let buffer =
        device.create_buffer(&wgpu::BufferDescriptor { label: Some(label), size, usage, mapped_at_creation: true });
    match buffer.get_mapped_range_mut(..) {
        Ok(mut view) => view.slice(..contents.len()).copy_from_slice(contents),
        Err(e) => tracing::error!("GPU buffer {label} cannot be filled: {e}"),
    }
    buffer.unmap();
    buffer
}

/// A uniform buffer holding `value`.
pub fn uniform_buffer<T: bytemuck::Pod>(device: &wgpu::Device, label: &str, value: &T) -> wgpu::Buffer {
    buffer_init(device, label, bytemuck::bytes_of(value), wgpu::BufferUsages::UNIFORM)
}

/// A read-only (kernel input) storage buffer holding `values`.
pub fn storage_buffer_from<T: bytemuck::Pod>(device: &wgpu::Device, label: &str, values: &[T]) -> wgpu::Buffer {
    buffer_init(device, label, bytemuck::cast_slice(values), wgpu::BufferUsages::STORAGE)
}

/// A storage buffer of `size_bytes` filled with [`SENTINEL_BYTE`], usable as a copy source.
pub fn storage_buffer_with_sentinel(device: &wgpu::Device, label: &str, size_bytes: u64) -> wgpu::Buffer {
    let usage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST;
    buffer_init(device, label, &vec![SENTINEL_BYTE; size_bytes as usize], usage)
}

/// Copy `size_bytes` of `source` into a staging buffer, wait, and return the bytes.
pub fn read_buffer(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    source: &wgpu::Buffer,
    size_bytes: u64,
) -> Result<Vec<u8>> {
    let staging = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size: size_bytes,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("readback") });
    encoder.copy_buffer_to_buffer(source, 0, &staging, 0, size_bytes);
    queue.submit([encoder.finish()]);
    read_mapped(device, &staging)
}

/// Map a `MAP_READ` buffer whose copy has been submitted, wait, return its bytes and unmap it (so a
/// resident staging buffer can be reused by the next submission).
pub fn read_mapped(device: &wgpu::Device, staging: &wgpu::Buffer) -> Result<Vec<u8>> {
    let (sender, receiver) = std::sync::mpsc::channel();
    staging.slice(..).map_async(wgpu::MapMode::Read, move |r| {
        // A send fails only when the receiver is gone, i.e. this function already returned: the
        // mapping result then has nobody to report to.
        let _ = sender.send(r);
    });
    // A readback fails when the device is gone (driver reset, out of memory, destroyed) or an
    // earlier command was invalid; say so rather than only wgpu's words.
    let lost = |what: &str, e: &dyn std::fmt::Display| {
        match super::context::check_device(device) {
        Err(known) => known,
        Ok(()) => Error::Gpu(format!(
            "readback {what} failed ({e}): the GPU device was lost or a command was invalid; rerun, or use --backend cpu"
        )),
    }
    };
    device.poll(wgpu::PollType::Wait { submission_index: None, timeout: None }).map_err(|e| lost("poll", &e))?;
    receiver.recv().map_err(|e| lost("callback", &e))?.map_err(|e| lost("map", &e))?;
    // A command that failed outside an error scope left this buffer unwritten: not a result.
    super::context::check_device(device)?;
    let bytes =
        staging.slice(..).get_mapped_range().map_err(|e| Error::Gpu(format!("get_mapped_range: {e}")))?.to_vec();
    staging.unmap();
    Ok(bytes)
}

/// Bytes of a `width_px * height_px` per-pixel map of `bytes_per_pixel`, checked to be non-empty
/// and to fit one storage binding of `max_binding_bytes`; `what` names the map in the error.
pub fn map_bytes_within_binding(
    what: &str,
    width_px: u32,
    height_px: u32,
    bytes_per_pixel: u64,
    max_binding_bytes: u64,
) -> Result<u64> {
    let map_bytes = u64::from(width_px) * u64::from(height_px) * bytes_per_pixel;
    if map_bytes == 0 || map_bytes > max_binding_bytes {
        return Err(crate::Error::InvalidInput(format!(
            "{what} {width_px}x{height_px} px needs {map_bytes} bytes; one binding holds 1..={max_binding_bytes} bytes"
        )));
    }
    Ok(map_bytes)
}
