//! Camera models (OpenCV pinhole + Brown-Conrady, OpenCV fisheye, equirectangular), projection with
//! typed reject reasons, iterative undistortion, photogrammetric IOP conversion.

mod brown_conrady;
mod domain;
pub mod equirectangular;
mod intrinsics;
mod iop;
mod kannala_brandt;
mod reject;

pub use brown_conrady::{BrownConrady, PINHOLE_MAX_NORMALIZED_RADIUS};
pub use intrinsics::Intrinsics;
pub use iop::PhotogrammetricIop;
pub use kannala_brandt::{KannalaBrandt, FISHEYE_MAX_THETA_RAD};
pub use reject::{ImagePoint, RejectReason};

use glam::{DVec2, DVec3};
use serde::{Deserialize, Serialize};

use crate::{Error, Result};

/// Default [`Camera::min_depth_m`].
pub const DEFAULT_MIN_DEPTH_M: f64 = 0.05;

/// What [`Camera::max_normalized_radius`] returns for the equirectangular model, which has no domain
/// limit (the GPU ignores it for that model).
pub const EQUIRECTANGULAR_MAX_NORMALIZED_RADIUS: f64 = f64::MAX;

/// How a camera maps a direction in its frame (x right, y down, z forward) to a pixel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum CameraModel {
    /// OpenCV pinhole with Brown-Conrady distortion (`cv2.projectPoints`).
    Pinhole { intrinsics: Intrinsics, distortion: BrownConrady },
    /// OpenCV fisheye, Kannala-Brandt (`cv2.fisheye.projectPoints`).
    Fisheye { intrinsics: Intrinsics, distortion: KannalaBrandt },
    /// 360-degree panorama, see [`equirectangular::pixel_of_direction`].
    Equirectangular,
}

impl CameraModel {
    /// The domain bound of the model, see [`Camera::max_normalized_radius`]; scans the distortion
    /// curve, so [`Camera`] computes it once.
    pub fn max_normalized_radius(&self) -> f64 {
        match self {
            Self::Pinhole { distortion, .. } => distortion.max_normalized_radius(),
            Self::Fisheye { distortion, .. } => distortion.max_theta_rad().tan(),
            Self::Equirectangular => EQUIRECTANGULAR_MAX_NORMALIZED_RADIUS,
        }
    }
}

/// A camera: model, image size and depth limits. The domain bound is computed from `model` at
/// construction: after changing `model`, rebuild with [`Camera::new`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(from = "CameraFields", into = "CameraFields")]
pub struct Camera {
    /// The projection model and its parameters.
    pub model: CameraModel,
    /// Image width, pixels.
    pub width_px: u32,
    /// Image height, pixels.
    pub height_px: u32,
    /// Points nearer than this (z for pinhole and fisheye, range for equirectangular) are
    /// [`RejectReason::BehindCamera`].
    pub min_depth_m: f64,
    /// Points farther than this from the centre are [`RejectReason::BeyondRange`].
    pub max_range_m: f64,
    /// Cached `model.max_normalized_radius()`.
    max_normalized_radius: f64,
}

/// [`Camera`]'s serialized form: its public fields (the domain bound is recomputed on load).
/// `min_depth_m` may be left out (default [`DEFAULT_MIN_DEPTH_M`]); `max_range_m` may be left out or
/// null for "no limit" (JSON has no infinity).
#[derive(Serialize, Deserialize)]
struct CameraFields {
    model: CameraModel,
    width_px: u32,
    height_px: u32,
    #[serde(default = "default_min_depth_m")]
    min_depth_m: f64,
    #[serde(default)]
    max_range_m: Option<f64>,
}

fn default_min_depth_m() -> f64 {
    DEFAULT_MIN_DEPTH_M
}

impl From<CameraFields> for Camera {
    fn from(fields: CameraFields) -> Self {
        Self {
            min_depth_m: fields.min_depth_m,
            max_range_m: fields.max_range_m.unwrap_or(f64::INFINITY),
            ..Self::new(fields.model, fields.width_px, fields.height_px)
        }
    }
}

impl From<Camera> for CameraFields {
    fn from(camera: Camera) -> Self {
        Self {
            model: camera.model,
            width_px: camera.width_px,
            height_px: camera.height_px,
            min_depth_m: camera.min_depth_m,
            max_range_m: (camera.max_range_m != f64::INFINITY).then_some(camera.max_range_m),
        }
    }
}

impl Camera {
    /// A camera of any model, `min_depth_m` = [`DEFAULT_MIN_DEPTH_M`], no range limit.
    pub fn new(model: CameraModel, width_px: u32, height_px: u32) -> Self {
        Self {
            model,
            width_px,
            height_px,
            min_depth_m: DEFAULT_MIN_DEPTH_M,
            max_range_m: f64::INFINITY,
            max_normalized_radius: model.max_normalized_radius(),
        }
    }

    /// An OpenCV pinhole camera with Brown-Conrady distortion.
    pub fn pinhole(width_px: u32, height_px: u32, intrinsics: Intrinsics, distortion: BrownConrady) -> Self {
        Self::new(CameraModel::Pinhole { intrinsics, distortion }, width_px, height_px)
    }

    /// An OpenCV fisheye (Kannala-Brandt) camera.
    pub fn fisheye(width_px: u32, height_px: u32, intrinsics: Intrinsics, distortion: KannalaBrandt) -> Self {
        Self::new(CameraModel::Fisheye { intrinsics, distortion }, width_px, height_px)
    }

    /// A 360-degree equirectangular panorama.
    pub fn equirectangular(width_px: u32, height_px: u32) -> Self {
        Self::new(CameraModel::Equirectangular, width_px, height_px)
    }

    /// The largest normalized radius `hypot(x/z, y/z)` the model accepts: where the distortion curve
    /// first stops increasing (pinhole: `r * radial(r)`, capped at [`PINHOLE_MAX_NORMALIZED_RADIUS`];
    /// fisheye: `theta_d(theta)`, as `tan(theta)` with theta capped at [`FISHEYE_MAX_THETA_RAD`]);
    /// beyond it a point would land on a wrong pixel. [`EQUIRECTANGULAR_MAX_NORMALIZED_RADIUS`] for
    /// the equirectangular model. The GPU kernel receives this value.
    pub fn max_normalized_radius(&self) -> f64 {
        self.max_normalized_radius
    }

    /// The pixel of a point in the camera frame, or why it has none. Checks, in order: NonFinite,
    /// BehindCamera (`z < min_depth_m`; equirectangular: `range < min_depth_m`), BeyondRange
    /// (`range > max_range_m`), OutsideModelDomain (`hypot(x/z, y/z) > max_normalized_radius()`,
    /// not for equirectangular), OutsideImage (outside `[-0.5, w - 0.5) x [-0.5, h - 0.5)`).
    /// Keep in sync with the WGSL projection kernel.
    pub fn project(&self, point_in_camera: DVec3) -> std::result::Result<ImagePoint, RejectReason> {
        if !point_in_camera.is_finite() {
            return Err(RejectReason::NonFinite);
        }
        let range_m = point_in_camera.length();
        let (pixel, depth_m) = match &self.model {
            CameraModel::Equirectangular => {
                if range_m < self.min_depth_m {
                    return Err(RejectReason::BehindCamera);
                }
                if range_m > self.max_range_m {
                    return Err(RejectReason::BeyondRange);
                }
                let pixel = equirectangular::pixel_of_direction(point_in_camera, self.width_px, self.height_px);
                (pixel, range_m)
            }
            CameraModel::Pinhole { intrinsics, .. } | CameraModel::Fisheye { intrinsics, .. } => {
                let z = point_in_camera.z;
                if z < self.min_depth_m {
                    return Err(RejectReason::BehindCamera);
                }
                if range_m > self.max_range_m {
                    return Err(RejectReason::BeyondRange);
                }
                let normalized = DVec2::new(point_in_camera.x / z, point_in_camera.y / z);
                let radius = normalized.length();
                // A NaN radius (z = 0 with min_depth_m = 0) is outside the domain too.
                if radius.is_nan() || radius > self.max_normalized_radius {
                    return Err(RejectReason::OutsideModelDomain);
                }
                let distorted = match &self.model {
                    CameraModel::Pinhole { distortion, .. } => distortion.distort(normalized),
                    CameraModel::Fisheye { distortion, .. } => distortion.distort(normalized),
                    CameraModel::Equirectangular => normalized,
                };
                (intrinsics.pixel_from_normalized(distorted), z)
            }
        };
        if !self.contains_pixel(pixel) {
            return Err(RejectReason::OutsideImage);
        }
        Ok(ImagePoint { pixel, depth_m, range_m })
    }

    /// Whether a pixel lies in `[-0.5, width - 0.5) x [-0.5, height - 0.5)` (false for NaN).
    pub fn contains_pixel(&self, pixel: DVec2) -> bool {
        pixel.x >= -0.5
            && pixel.x < f64::from(self.width_px) - 0.5
            && pixel.y >= -0.5
            && pixel.y < f64::from(self.height_px) - 0.5
    }

    /// The unit ray (camera frame) through a pixel, by iterative undistortion (pinhole: damped
    /// Newton; fisheye: bisection on theta). An error, never a wrong ray, when the pixel is not
    /// finite, the intrinsics are invalid, the iteration does not converge or the pixel has no ray
    /// within [`Self::max_normalized_radius`]. Pixels outside the image are allowed.
    pub fn pixel_to_ray(&self, pixel: DVec2) -> Result<DVec3> {
        if !pixel.is_finite() {
            return Err(Error::InvalidInput(format!("pixel ({}, {}) is not finite", pixel.x, pixel.y)));
        }
        match &self.model {
            CameraModel::Equirectangular => Ok(equirectangular::ray_of_pixel(pixel, self.width_px, self.height_px)),
            CameraModel::Pinhole { intrinsics, distortion } => {
                let distorted = valid(intrinsics)?.normalized_from_pixel(pixel);
                let normalized = distortion.undistort(distorted, self.max_normalized_radius)?;
                Ok(normalized.extend(1.0).normalize())
            }
            CameraModel::Fisheye { intrinsics, distortion } => {
                let distorted = valid(intrinsics)?.normalized_from_pixel(pixel);
                distortion.undistort_to_ray(distorted, self.max_normalized_radius.atan())
            }
        }
    }
}

fn valid(intrinsics: &Intrinsics) -> Result<&Intrinsics> {
    if intrinsics.is_valid() {
        Ok(intrinsics)
    } else {
        Err(Error::InvalidInput(format!(
            "camera intrinsics must be finite with positive focal lengths, got {intrinsics:?}"
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn serde_round_trip_recomputes_the_domain_and_keeps_infinite_range() {
        let strong = BrownConrady { k1: -0.45, k2: 0.25, k3: -0.08, ..Default::default() };
        let intrinsics = Intrinsics { fx: 700.0, fy: 700.0, cx: 799.5, cy: 599.5 };
        let mut limited = Camera::equirectangular(2000, 1000);
        limited.max_range_m = 120.0;
        let cameras = [
            Camera::pinhole(1600, 1200, intrinsics, strong),
            Camera::fisheye(1600, 1200, intrinsics, KannalaBrandt { k1: -0.5, ..Default::default() }),
            limited,
        ];
        for camera in cameras {
            let json = serde_json::to_string(&camera).unwrap();
            let back: Camera = serde_json::from_str(&json).unwrap();
            assert_eq!(back, camera, "{json}");
            assert_eq!(back.max_normalized_radius(), camera.max_normalized_radius());
        }
        let minimal: Camera =
            serde_json::from_str(r#"{"model":"Equirectangular","width_px":8,"height_px":4}"#).unwrap();
        assert_eq!((minimal.min_depth_m, minimal.max_range_m), (DEFAULT_MIN_DEPTH_M, f64::INFINITY));
    }
}
