//! The `--json` summary of a colorize run.

use serde::Serialize;

use super::colorize_blend::ColorPolicy;
use super::colorize_diagnosis::ColorizeDiagnosis;
use super::colorize_exposure::ExposureSolution;

/// What a colorize run did (`--json`).
#[derive(Debug, Clone, Default, Serialize)]
pub struct ColorizeSummary {
    pub points_in: u64,
    /// Points given a colour (JSON key kept as users script against it).
    #[serde(rename = "points_coloured")]
    pub points_colored: u64,
    /// Points no image saw: the input's RGB (or `uncolored_rgb`), image_id u32::MAX, view_count 0.
    #[serde(rename = "points_uncoloured")]
    pub points_uncolored: u64,
    pub images_in_project: u64,
    /// Images that saw at least one point.
    pub images_used: u64,
    /// Images skipped because they could not be decoded or had the wrong size (warned).
    pub images_undecodable: u64,
    /// Images skipped because their time is outside the trajectory (warned).
    pub images_outside_trajectory: u64,
    /// Chunks with no candidate image in their time window.
    pub chunks_without_images: u64,
    pub chunks: u64,
    /// Point-in-image visibility tests (in view of a candidate image).
    pub visibility_tests: u64,
    pub elapsed_s: f64,
    pub points_per_s: f64,
    pub visibility_tests_per_s: f64,
    /// "gpu" or "cpu".
    pub backend: String,
    pub policy: ColorPolicy,
    pub depth_test: bool,
    /// Why few points were coloured (set when under
    /// [`super::colorize_diagnosis::DIAGNOSE_BELOW_COLORED_FRACTION`] of them were).
    pub diagnosis: Option<ColorizeDiagnosis>,
    /// The per-image gains `--solve-exposure` solved (absent without it).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub exposure: Option<ExposureSolution>,
}

impl ColorizeSummary {
    /// Coloured points / points in (0 for no points).
    pub fn colored_fraction(&self) -> f64 {
        self.points_colored as f64 / self.points_in.max(1) as f64
    }
}
