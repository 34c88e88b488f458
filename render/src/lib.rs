//! Off-screen wgpu renderer for georay (point clouds, image overlays); knows only plain matrices.
//!
//! [`PointCloudRenderer`] takes the caller's `wgpu::Device` and `wgpu::Queue`; points arrive as
//! f32 positions relative to a local origin the caller chose (see [`PointScene`]). Overlays are
//! drawn on the CPU into [`RgbaImage`]s, deterministically.

#![warn(missing_docs)]

mod colormap;
mod colormap_tables;
mod error;
mod frame;
mod image;
mod output;
pub mod overlay;
mod pod;
mod readback;
mod renderer;
mod scene;

pub use colormap::ColorMap;
pub use error::{Error, Result};
pub use frame::Frame;
pub use image::{DepthImage, RgbaImage};
pub use output::{encode_png, write_depth_exr, write_png};
pub use renderer::PointCloudRenderer;
pub use scene::{EyeDomeLighting, PointColors, PointScene, View};
