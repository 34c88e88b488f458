//! Reprojection residuals of measured check points: one per observation, and their mean / max /
//! RMS per image and per camera.

use glam::DVec2;
use serde::Serialize;

use crate::camera::RejectReason;

/// One measured pixel against the surveyed point projected through the delivered project.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ObservationResidual {
    /// Check point name.
    pub point: String,
    pub camera: String,
    pub image: String,
    /// Index into the catalogue's images.
    pub image_index: usize,
    /// The measured pixel.
    pub pixel_measured: DVec2,
    /// The surveyed point projected into the image; None when it does not project.
    pub pixel_projected: Option<DVec2>,
    /// Why it does not project.
    pub reject: Option<RejectReason>,
    /// `pixel_measured - pixel_projected`, pixels.
    pub residual_px: Option<DVec2>,
    /// Length of the residual, pixels.
    pub residual_norm_px: Option<f64>,
    /// Residual above the outlier threshold, or the point does not project.
    pub outlier: bool,
}

/// Mean, largest and RMS residual of a set of observations (0 when it has none).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct ResidualStats {
    /// Observations whose point projects (the statistics' sample).
    pub observations: usize,
    pub mean_px: f64,
    pub max_px: f64,
    pub rms_px: f64,
}

impl ResidualStats {
    /// The statistics of `residuals` (pixels).
    pub fn of(residuals: impl Iterator<Item = f64>) -> Self {
        let (mut n, mut sum, mut sum_sq, mut max) = (0usize, 0.0, 0.0, 0.0f64);
        for r in residuals {
            n += 1;
            sum += r;
            sum_sq += r * r;
            max = max.max(r);
        }
        if n == 0 {
            return Self::default();
        }
        Self { observations: n, mean_px: sum / n as f64, max_px: max, rms_px: (sum_sq / n as f64).sqrt() }
    }
}

/// Residuals of one image.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ImageResiduals {
    pub camera: String,
    pub image: String,
    #[serde(flatten)]
    pub stats: ResidualStats,
}

/// Residuals of one camera's images.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CameraResiduals {
    pub camera: String,
    /// Images with at least one measured check point.
    pub images: usize,
    #[serde(flatten)]
    pub stats: ResidualStats,
}
