//! Camera masks: which pixels of a camera's images may give colour (non-zero mask pixels).

use std::path::Path;

use crate::camera::Camera;
use crate::{Error, Result};

/// Per-camera mask: true = usable pixel (the mask image's pixel is non-zero).
#[derive(Debug, Clone)]
pub struct Mask {
    width_px: u32,
    usable: Vec<bool>,
}

impl Mask {
    /// Whether the pixel nearest `(u_px, v_px)` may be used; false outside the mask (a column past
    /// the right edge must not wrap onto the next row, nor a negative one clamp onto column 0).
    pub fn allows(&self, u_px: f32, v_px: f32) -> bool {
        let (x, y) = ((u_px + 0.5).floor(), (v_px + 0.5).floor());
        if !(x >= 0.0 && y >= 0.0 && x < self.width_px as f32) {
            return false;
        }
        self.allows_index(y as usize * self.width_px as usize + x as usize)
    }

    /// Whether pixel `index` (row-major) may be used; false past the end.
    pub fn allows_index(&self, index: usize) -> bool {
        self.usable.get(index).copied().unwrap_or(false)
    }
}

/// Load a mask; its size must be the camera's.
pub fn read_mask(path: &Path, camera: &Camera) -> Result<Mask> {
    let decode = |e: image::ImageError| match e {
        image::ImageError::IoError(io) => Error::io(path, io),
        other => Error::format(path, None, format!("mask: expected a PNG or JPEG image: {other}")),
    };
    let reader = image::ImageReader::open(path).map_err(|e| Error::io(path, e))?;
    let img = reader.with_guessed_format().map_err(|e| Error::io(path, e))?.decode().map_err(decode)?;
    if img.width() != camera.width_px || img.height() != camera.height_px {
        return Err(Error::InvalidInput(format!(
            "mask {} is {}x{} px but the camera images are {}x{} px",
            path.display(),
            img.width(),
            img.height(),
            camera.width_px,
            camera.height_px
        )));
    }
    // Non-zero at the file's own bit depth: going through 8 bits would round 16-bit values 1..128
    // to 0 and mask pixels the file marks usable.
    let usable = img.to_rgb16().pixels().map(|p| p.0 != [0, 0, 0]).collect();
    Ok(Mask { width_px: img.width(), usable })
}
