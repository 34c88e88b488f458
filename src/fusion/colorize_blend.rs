//! Colorize policies: which of the images that see a point gives its colour, or how they blend.

use serde::Serialize;

/// How the images that see a point (in view, not occluded, not masked) colour it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "snake_case")]
pub enum ColorPolicy {
    /// The image taken closest in time to the point's own GPS time (least motion in between);
    /// points without a time fall back to the nearest camera.
    NearestTime,
    /// The image whose camera is nearest the point (highest ground resolution).
    #[default]
    NearestDistance,
    /// The image where the point is nearest the optical axis (smallest off-axis angle: least lens
    /// distortion and vignetting).
    BestAngle,
    /// Every seeing image blended with weight `cos^2(off-axis angle) / max(range, 1 m)^2`; the
    /// recorded image id is the heaviest one.
    Weighted,
}

/// What one image contributes to one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    /// The image's id.
    pub image_id: u32,
    /// Bilinear colour, 0..255 per channel.
    pub rgb: [f32; 3],
    /// |point time - image time|, seconds (None when the point has no time).
    pub time_gap_s: Option<f64>,
    /// Camera-to-point distance, metres.
    pub range_m: f64,
    /// Angle between the ray and the optical axis, radians.
    pub off_axis_rad: f64,
}

/// Running choice or blend of one point over the images, fed in ascending image id, so ties go to
/// the lower id and the result does not depend on threads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointColor {
    /// Images that saw the point.
    pub view_count: u16,
    /// Chosen (or heaviest) image; `u32::MAX` = uncoloured.
    pub image_id: u32,
    best_score: f64,
    sum_rgb: [f64; 3],
    sum_weight: f64,
}

impl Default for PointColor {
    fn default() -> Self {
        Self {
            view_count: 0,
            image_id: UNCOLORED_IMAGE_ID,
            best_score: f64::INFINITY,
            sum_rgb: [0.0; 3],
            sum_weight: 0.0,
        }
    }
}

/// `image_id` of a point no image saw (its RGB is 0 and its view_count 0).
pub const UNCOLORED_IMAGE_ID: u32 = u32::MAX;

impl PointColor {
    /// Take one observation into account under `policy`.
    pub fn add(&mut self, policy: ColorPolicy, o: &Observation) {
        self.view_count = self.view_count.saturating_add(1);
        let score = match policy {
            ColorPolicy::NearestTime => o.time_gap_s.unwrap_or(o.range_m),
            ColorPolicy::NearestDistance => o.range_m,
            ColorPolicy::BestAngle => o.off_axis_rad,
            ColorPolicy::Weighted => {
                let w = o.off_axis_rad.cos().powi(2) / o.range_m.max(1.0).powi(2);
                for (s, c) in self.sum_rgb.iter_mut().zip(o.rgb) {
                    *s += w * f64::from(c);
                }
                self.sum_weight += w;
                -w
            }
        };
        if score < self.best_score {
            self.best_score = score;
            self.image_id = o.image_id;
            if policy != ColorPolicy::Weighted {
                self.sum_rgb = o.rgb.map(f64::from);
                self.sum_weight = 1.0;
            }
        }
    }

    /// Whether some image coloured the point.
    pub fn is_colored(&self) -> bool {
        self.image_id != UNCOLORED_IMAGE_ID
    }

    /// Final 16-bit LAS colour: 8-bit scale times 257 (255 -> 65535), rounded; 0 when uncoloured.
    pub fn rgb_u16(&self) -> [u16; 3] {
        if !self.is_colored() || self.sum_weight.is_nan() || self.sum_weight <= 0.0 {
            return [0; 3];
        }
        self.sum_rgb.map(|s| ((s / self.sum_weight).clamp(0.0, 255.0) * 257.0).round() as u16)
    }
}
