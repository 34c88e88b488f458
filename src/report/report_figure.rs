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

    /// The figure of a PNG already written under the report folder `out` (its path made relative).
    pub fn from_png(out: &std::path::Path, png: &std::path::Path, caption: String) -> crate::Result<Self> {
        let image = super::draw::load_image(png, 1.0)?;
        let file = png.strip_prefix(out).unwrap_or(png).to_string_lossy().replace('\\', "/");
        Ok(Self::new(&file, caption, &image))
    }
}
