//! Colorize policies: which of the images that see a point gives its colour, or how they blend.

use serde::Serialize;

/// How the images that see a point (in view, not occluded, not masked) colour it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, serde::Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "snake_case")]
pub enum ColorPolicy {
    /// The image taken closest in time to the point's own GPS time (least motion in between);
    /// points without a time fall back to the nearest camera.
    NearestTime,
    /// The image whose camera is nearest the point (highest ground resolution).
    NearestDistance,
    /// The image where the point is nearest the optical axis (smallest off-axis angle: least lens
    /// distortion and vignetting).
    BestAngle,
    /// Every seeing image blended with weight `cos^2(off-axis angle) / max(range, 1 m)^2`; the
    /// recorded image id is the heaviest one.
    Weighted,
    /// Robust colour from several views (the default): of the [`MEDOID_VIEWS`] best-ranked images
    /// that see the point (images within the occluder window of the point's time first, then the
    /// nearest), the observed colour with the smallest summed L1 distance to the others (the
    /// medoid, ties to the nearer image; its image is the image id), so one view that sees another
    /// surface cannot paint the point. 200 m corridor, surface-level truth (benches/README.md):
    /// painted-through 1.22 %, visible-uncoloured 0.78 %.
    #[default]
    Medoid,
}

/// Views the [`ColorPolicy::Medoid`] policy keeps per point (the nearest ones).
pub const MEDOID_VIEWS: usize = 3;

/// One kept view of a point: rank tier, camera distance, image, colour.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct ViewSample {
    /// 0 = the image's depth map holds the point's own scan time (time gap within the occluder
    /// window), 1 = not: ranked after every tier-0 view.
    tier: u8,
    range_m: f32,
    image_id: u32,
    rgb: [f32; 3],
}

/// The [`MEDOID_VIEWS`] best views of one point, best first: views whose depth map holds the
/// point's own neighbourhood (time gap within the occluder window) before the others, then nearest
/// first (fed in ascending image id, a later view of equal rank goes after the earlier:
/// thread-independent). On the 200 m corridor half the points painted through were coloured from
/// an image more than the occluder window away although an image within it truly sees them.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NearestViews {
    len: u8,
    views: [ViewSample; MEDOID_VIEWS],
}

impl NearestViews {
    /// Keep `o` if it is among the nearest views so far (every view in the first tier).
    pub fn add(&mut self, o: &Observation) {
        self.add_ranked(o, true);
    }

    /// Keep `o` if it is among the best views so far; `in_occluder_window`: the image's depth map
    /// holds the points scanned at the point's time (tier 0), else it ranks after those.
    pub fn add_ranked(&mut self, o: &Observation, in_occluder_window: bool) {
        let tier = u8::from(!in_occluder_window);
        let v = ViewSample { tier, range_m: o.range_m as f32, image_id: o.image_id, rgb: o.rgb };
        let len = usize::from(self.len);
        let before = |w: &ViewSample| (v.tier, v.range_m) < (w.tier, w.range_m);
        let at = self.views[..len].iter().position(before).unwrap_or(len);
        if at >= MEDOID_VIEWS {
            return;
        }
        let last = len.min(MEDOID_VIEWS - 1);
        self.views.copy_within(at..last, at + 1);
        self.views[at] = v;
        self.len = (len + 1).min(MEDOID_VIEWS) as u8;
    }

    /// The medoid view's (image id, colour); None when no view was kept.
    pub fn medoid(&self) -> Option<(u32, [f32; 3])> {
        let views = &self.views[..usize::from(self.len)];
        let cost = |a: &ViewSample| -> f32 {
            views.iter().map(|b| a.rgb.iter().zip(&b.rgb).map(|(x, y)| (x - y).abs()).sum::<f32>()).sum()
        };
        let mut best: Option<(f32, &ViewSample)> = None;
        for v in views {
            let c = cost(v);
            if best.is_none_or(|(b, _)| c < b) {
                best = Some((c, v));
            }
        }
        best.map(|(_, v)| (v.image_id, v.rgb))
    }
}

/// Final 16-bit LAS colour of an 8-bit-scale RGB: times 257 (255 -> 65535), rounded, clamped.
pub fn rgb_u16_of(rgb: [f32; 3]) -> [u16; 3] {
    rgb.map(|c| (f64::from(c).clamp(0.0, 255.0) * 257.0).round() as u16)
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
    /// Angle between the ray and the optical axis, radians (colorize fills it only for the
    /// best-angle and weighted policies, NaN otherwise).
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
            ColorPolicy::NearestDistance | ColorPolicy::Medoid => o.range_m,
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
