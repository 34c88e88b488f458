//! f64 oracle for visibility_sample: the same decisions written out plainly in f64, bilinear as a
//! weighted sum of the four pixels, plus each point's margin to the occlusion boundary.

use crate::kernels::project_points::ProjectedPoint;
use crate::kernels::splat_depth::EMPTY_DEPTH_BITS;
use crate::kernels::visibility_sample::{
    VisibilityParams, STATUS_MASKED, STATUS_NOT_IN_IMAGE, STATUS_OCCLUDED, STATUS_VISIBLE,
};

/// The oracle's answer for one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceSample {
    /// Bilinear colour times the gain (0 unless visible).
    pub rgb: [f64; 3],
    /// `STATUS_*` code.
    pub status: u32,
    /// `nearest_m + tolerance_m - depth_m` in f64 where a depth test was made (>= 0 visible), else
    /// None. Where it is within f32 rounding of 0 the kernel's f32 comparison may decide the other way.
    pub occlusion_margin_m: Option<f64>,
}

/// One [`ReferenceSample`] per point of `projected`; maps as for the kernel (row-major
/// `width_px * height_px`; `depth_bits` unused when `params.depth_test` is 0).
pub fn visibility_sample(
    params: &VisibilityParams,
    projected: &[ProjectedPoint],
    depth_bits: &[u32],
    image_rgba: &[u32],
) -> Vec<ReferenceSample> {
    projected.iter().map(|p| sample_one(params, p, depth_bits, image_rgba)).collect()
}

fn sample_one(params: &VisibilityParams, p: &ProjectedPoint, depth_bits: &[u32], image: &[u32]) -> ReferenceSample {
    let none = |status| ReferenceSample { rgb: [0.0; 3], status, occlusion_margin_m: None };
    let (u, v, depth) = (f64::from(p.u_px), f64::from(p.v_px), f64::from(p.depth_m));
    if p.code != 0 || !(u.is_finite() && v.is_finite() && depth.is_finite()) {
        return none(STATUS_NOT_IN_IMAGE);
    }
    let (w, h) = (i64::from(params.width_px), i64::from(params.height_px));
    // Nearest pixel centre (OpenCV: centres at integers), exact in f64. The kernel's f32
    // floor(u + 0.5) equals it for every f32 u but one, 0.5 - 2^-25, where u + 0.5 rounds to 1.
    let (nx, ny) = ((u + 0.5).floor() as i64, (v + 0.5).floor() as i64);
    if !((0..w).contains(&nx) && (0..h).contains(&ny)) {
        return none(STATUS_NOT_IN_IMAGE);
    }
    let pixel = (ny * w + nx) as usize;
    let usable = image.get(pixel).is_some_and(|px| px >> 24 != 0);
    if !usable {
        return none(STATUS_MASKED);
    }
    let mut occlusion_margin_m = None;
    // u64 keys (2 words per pixel) hold the depth bits in their high, second little-endian word.
    let words = params.depth_words_per_pixel.max(1) as usize;
    let stored = depth_bits.get(pixel * words + words - 1).copied().unwrap_or(EMPTY_DEPTH_BITS);
    if params.depth_test != 0 && stored != EMPTY_DEPTH_BITS {
        let nearest = f64::from(f32::from_bits(stored));
        let tolerance = f64::from(params.tolerance_absolute_m) + f64::from(params.tolerance_relative) * depth;
        let margin = nearest + tolerance - depth;
        if margin.is_nan() || margin < 0.0 {
            return ReferenceSample { rgb: [0.0; 3], status: STATUS_OCCLUDED, occlusion_margin_m: Some(margin) };
        }
        occlusion_margin_m = Some(margin);
    }
    let channel = |x: i64, y: i64, k: u32| {
        let px = image.get((y.clamp(0, h - 1) * w + x.clamp(0, w - 1)) as usize).copied().unwrap_or(0);
        f64::from((px >> (8 * k)) & 0xFF)
    };
    let (x0, y0) = (u.floor(), v.floor());
    let (fx, fy) = (u - x0, v - y0);
    let (x0, y0) = (x0 as i64, y0 as i64);
    let rgb = [0, 1, 2].map(|k| {
        let sum = (1.0 - fx) * (1.0 - fy) * channel(x0, y0, k)
            + fx * (1.0 - fy) * channel(x0 + 1, y0, k)
            + (1.0 - fx) * fy * channel(x0, y0 + 1, k)
            + fx * fy * channel(x0 + 1, y0 + 1, k);
        sum * f64::from(params.gain)
    });
    ReferenceSample { rgb, status: STATUS_VISIBLE, occlusion_margin_m }
}
