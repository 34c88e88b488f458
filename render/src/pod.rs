//! Structs shared with the WGSL shaders (`#[repr(C)]`, Pod, sizes asserted).

use bytemuck::{Pod, Zeroable};

/// Colour modes of [`PointUniforms::color_mode`].
pub(crate) const COLOR_MODE_UNIFORM: u32 = 0;
/// Per-point packed RGBA8.
pub(crate) const COLOR_MODE_RGB: u32 = 1;
/// Per-point f32 scalar through the look-up table.
pub(crate) const COLOR_MODE_SCALAR: u32 = 2;

/// Per-draw parameters of the point pass. Keep in sync with render/shaders/points.wgsl.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub(crate) struct PointUniforms {
    pub clip_from_world: [[f32; 4]; 4],
    pub viewport_px: [f32; 2],
    pub point_size_px: f32,
    pub color_mode: u32,
    pub scalar_min: f32,
    pub scalar_inv_range: f32,
    pub round_points: u32,
    pub _pad: u32,
    pub uniform_color: [f32; 4],
    pub lut: [[f32; 4]; 256],
}
const _: () = assert!(std::mem::size_of::<PointUniforms>() == 112 + 256 * 16);

/// One point instance: position in the local frame and either packed RGBA8 (`r` in the low
/// byte) or the f32 bits of its scalar. Keep in sync with render/shaders/points.wgsl.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub(crate) struct PointInstance {
    pub position: [f32; 3],
    pub value: u32,
}
const _: () = assert!(std::mem::size_of::<PointInstance>() == 16);

/// Parameters of the eye-dome lighting pass. Keep in sync with render/shaders/edl.wgsl.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub(crate) struct EdlUniforms {
    pub view_from_clip: [[f32; 4]; 4],
    pub strength: f32,
    pub radius_px: f32,
    pub _pad: [f32; 2],
}
const _: () = assert!(std::mem::size_of::<EdlUniforms>() == 80);
