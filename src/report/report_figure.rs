//! A figure of the report: a PNG in the report folder with a caption that carries its numbers.

use serde::Serialize;

/// One picture of the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Figure {
    /// Path relative to the report folder (`figures/...png`).
    pub file: String,
    /// What it shows, with its numbers.
    pub caption: String,
    pub width_px: u32,
    pub height_px: u32,
}

impl Figure {
    /// A figure of `image` written at `file` (relative to the report folder).
    pub fn new(file: &str, caption: String, image: &georay_render::RgbaImage) -> Self {
        Self { file: file.into(), caption, width_px: image.width, height_px: image.height }
    }
}
