//! Why a point did not project, as a code shared with WGSL, and the projected point itself.

use glam::DVec2;
use serde::{Deserialize, Serialize};

/// Why [`crate::camera::Camera::project`] rejected a point; checked in the order of the variants'
/// documentation in `project`. Keep the codes in sync with the WGSL projection kernel, where 0 means
/// "projected".
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[repr(u32)]
pub enum RejectReason {
    /// In front of the camera by less than `min_depth_m` (z for pinhole and fisheye, range for
    /// equirectangular).
    BehindCamera = 1,
    /// Projects outside `[-0.5, width - 0.5) x [-0.5, height - 0.5)` pixels.
    OutsideImage = 2,
    /// Farther than `max_range_m` from the camera centre.
    BeyondRange = 3,
    /// A coordinate of the input point is NaN or infinite.
    NonFinite = 4,
    /// Beyond the radius where the distortion polynomial folds back (see
    /// [`crate::camera::Camera::max_normalized_radius`]).
    OutsideModelDomain = 5,
}

impl RejectReason {
    /// Every reason, in code order.
    pub const ALL: [Self; 5] =
        [Self::BehindCamera, Self::OutsideImage, Self::BeyondRange, Self::NonFinite, Self::OutsideModelDomain];

    /// The code shared with WGSL (never 0, which means "projected").
    pub fn code(self) -> u32 {
        self as u32
    }

    /// The reason for a WGSL code; None for 0 ("projected") and unknown codes.
    pub fn from_code(code: u32) -> Option<Self> {
        Self::ALL.into_iter().find(|reason| reason.code() == code)
    }

    /// A stable snake_case name, for reports and JSON summaries.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::BehindCamera => "behind_camera",
            Self::OutsideImage => "outside_image",
            Self::BeyondRange => "beyond_range",
            Self::NonFinite => "non_finite",
            Self::OutsideModelDomain => "outside_model_domain",
        }
    }
}

impl std::fmt::Display for RejectReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A point that projected into the image.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ImagePoint {
    /// Pixel coordinates, OpenCV convention: the centre of the top-left pixel is (0, 0).
    pub pixel: DVec2,
    /// z in the camera frame for pinhole and fisheye; the range for equirectangular.
    pub depth_m: f64,
    /// Distance from the camera centre.
    pub range_m: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_round_trip_and_match_wgsl() {
        let expected = [
            (RejectReason::BehindCamera, 1, "behind_camera"),
            (RejectReason::OutsideImage, 2, "outside_image"),
            (RejectReason::BeyondRange, 3, "beyond_range"),
            (RejectReason::NonFinite, 4, "non_finite"),
            (RejectReason::OutsideModelDomain, 5, "outside_model_domain"),
        ];
        for (reason, code, name) in expected {
            assert_eq!(reason.code(), code);
            assert_eq!(RejectReason::from_code(code), Some(reason));
            assert_eq!(reason.as_str(), name);
            assert_eq!(reason.to_string(), name);
        }
        assert_eq!(RejectReason::from_code(0), None, "0 means projected");
        assert_eq!(RejectReason::from_code(6), None);
    }
}
