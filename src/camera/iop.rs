//! Photogrammetric interior orientation (principal distance, principal point offset in mm).

use glam::DVec2;
use serde::{Deserialize, Serialize};

use super::{BrownConrady, Camera, Intrinsics};
use crate::{Error, Result};

/// Interior orientation parameters as photogrammetry reports them. The image frame is the
/// photogrammetric one: origin at the image centre, x right, y up, millimetres on the sensor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PhotogrammetricIop {
    /// Principal distance c (calibrated focal length), mm.
    pub principal_distance_mm: f64,
    /// Principal point offset (xp, yp) from the image centre, mm, x right, y up.
    pub principal_point_offset_mm: DVec2,
    /// Side of a (square) pixel on the sensor, mm.
    pub pixel_size_mm: f64,
    /// Image width, pixels.
    pub width_px: u32,
    /// Image height, pixels.
    pub height_px: u32,
}

fn positive(name: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(Error::InvalidInput(format!("photogrammetric IOP: {name} must be positive and finite, got {value}")))
    }
}

impl Camera {
    /// The OpenCV pinhole camera of photogrammetric IOPs: `fx = fy = c / pixel_size`,
    /// `cx = width / 2 - 0.5 + xp / pixel_size`, `cy = height / 2 - 0.5 - yp / pixel_size` (the image
    /// centre is `(width / 2 - 0.5, height / 2 - 0.5)` with OpenCV's pixel-centre convention, and y
    /// flips). Photogrammetric distortion parameters (K1..K3, P1, P2 in mm) are not converted yet:
    /// the camera has no distortion.
    pub fn from_photogrammetric_iop(iop: &PhotogrammetricIop) -> Result<Self> {
        let principal_distance_mm = positive("principal_distance_mm", iop.principal_distance_mm)?;
        let pixel_size_mm = positive("pixel_size_mm", iop.pixel_size_mm)?;
        let offset_mm = iop.principal_point_offset_mm;
        if !offset_mm.is_finite() {
            return Err(Error::InvalidInput(format!(
                "photogrammetric IOP: principal_point_offset_mm must be finite, got ({}, {})",
                offset_mm.x, offset_mm.y
            )));
        }
        for (name, value) in [("width_px", iop.width_px), ("height_px", iop.height_px)] {
            if value == 0 {
                return Err(Error::InvalidInput(format!("photogrammetric IOP: {name} must be positive, got 0")));
            }
        }
        let focal_px = principal_distance_mm / pixel_size_mm;
        let intrinsics = Intrinsics {
            fx: focal_px,
            fy: focal_px,
            cx: f64::from(iop.width_px) / 2.0 - 0.5 + offset_mm.x / pixel_size_mm,
            cy: f64::from(iop.height_px) / 2.0 - 0.5 - offset_mm.y / pixel_size_mm,
        };
        Ok(Self::pinhole(iop.width_px, iop.height_px, intrinsics, BrownConrady::default()))
    }
}
