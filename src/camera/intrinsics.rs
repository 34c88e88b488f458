//! The pinhole intrinsic matrix: focal lengths and principal point in pixels.

use glam::DVec2;
use serde::{Deserialize, Serialize};

/// OpenCV camera matrix `[[fx, 0, cx], [0, fy, cy], [0, 0, 1]]`, without skew; pixels, with the centre
/// of the top-left pixel at (0, 0).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Intrinsics {
    /// Focal length along x, pixels.
    pub fx: f64,
    /// Focal length along y, pixels.
    pub fy: f64,
    /// Principal point x, pixels.
    pub cx: f64,
    /// Principal point y, pixels.
    pub cy: f64,
}

impl Intrinsics {
    /// Pixel from a (distorted) normalized image coordinate.
    pub fn pixel_from_normalized(&self, normalized: DVec2) -> DVec2 {
        DVec2::new(self.fx * normalized.x + self.cx, self.fy * normalized.y + self.cy)
    }

    /// (Distorted) normalized image coordinate from a pixel.
    pub fn normalized_from_pixel(&self, pixel: DVec2) -> DVec2 {
        DVec2::new((pixel.x - self.cx) / self.fx, (pixel.y - self.cy) / self.fy)
    }

    /// Whether all four values are finite and both focal lengths positive.
    pub fn is_valid(&self) -> bool {
        self.fx > 0.0
            && self.fy > 0.0
            && self.fx.is_finite()
            && self.fy.is_finite()
            && self.cx.is_finite()
            && self.cy.is_finite()
    }
}
