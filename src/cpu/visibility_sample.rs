//! CPU twin of shaders/visibility_sample.wgsl: the same tests in the same order, the same f32 sampling.

use rayon::prelude::*;

use crate::kernels::project_points::ProjectedPoint;
use crate::kernels::splat_depth::EMPTY_DEPTH_BITS;
use crate::kernels::visibility_sample::{
    VisibilityParams, VisibilitySample, STATUS_MASKED, STATUS_NOT_IN_IMAGE, STATUS_OCCLUDED, STATUS_VISIBLE,
};

/// Points per rayon task.
const POINTS_PER_TASK: usize = 16 * 1024;

/// Test and sample each of `projected` into `samples` (one per point), as the kernel does.
/// `depth_bits` (ignored when `params.depth_test` is 0) and `image_rgba` are row-major
/// `width_px * height_px`; a pixel beyond a short slice reads as empty depth / masked.
pub fn visibility_sample(
    params: &VisibilityParams,
    projected: &[ProjectedPoint],
    depth_bits: &[u32],
    image_rgba: &[u32],
    samples: &mut [VisibilitySample],
) {
    samples.par_chunks_mut(POINTS_PER_TASK).zip(projected.par_chunks(POINTS_PER_TASK)).for_each(|(out, pts)| {
        for (o, p) in out.iter_mut().zip(pts) {
            *o = sample_one(params, p, depth_bits, image_rgba);
        }
    });
}

fn status_only(status: u32) -> VisibilitySample {
    VisibilitySample { rgb: [0.0; 3], status }
}

fn sample_one(params: &VisibilityParams, p: &ProjectedPoint, depth_bits: &[u32], image: &[u32]) -> VisibilitySample {
    if p.code != 0 || !(p.u_px.is_finite() && p.v_px.is_finite() && p.depth_m.is_finite()) {
        return status_only(STATUS_NOT_IN_IMAGE);
    }
    let (nx, ny) = ((p.u_px + 0.5).floor(), (p.v_px + 0.5).floor());
    if !(nx >= 0.0 && ny >= 0.0 && nx < params.width_px as f32 && ny < params.height_px as f32) {
        return status_only(STATUS_NOT_IN_IMAGE);
    }
    let pixel = ny as usize * params.width_px as usize + nx as usize;
    if image.get(pixel).is_none_or(|px| px >> 24 == 0) {
        return status_only(STATUS_MASKED);
    }
    if params.depth_test != 0 {
        let words = params.depth_words_per_pixel.max(1) as usize;
        let bits = depth_bits.get(pixel * words + words - 1).copied().unwrap_or(EMPTY_DEPTH_BITS);
        if bits != EMPTY_DEPTH_BITS {
            let nearest_m = f32::from_bits(bits);
            let tolerance_m = params.tolerance_absolute_m + params.tolerance_relative * p.depth_m;
            // NaN compares false: counted as occluded, as in the kernel.
            let in_front = p.depth_m <= nearest_m + tolerance_m;
            if !in_front {
                return status_only(STATUS_OCCLUDED);
            }
        }
    }
    let rgb = sample_bilinear_rgba8(params.width_px, params.height_px, image, p.u_px, p.v_px, params.gain);
    VisibilitySample { rgb, status: STATUS_VISIBLE }
}

/// Bilinear RGB of packed RGBA8 pixels at `(u_px, v_px)` (pixel centres at integers), edges
/// clamped, times `gain`: `top = a + (b - a) fx`, `bottom = c + (d - c) fx`,
/// `(top + (bottom - top) fy) * gain`. A pixel beyond a short slice (or an empty image) reads as
/// black.
pub fn sample_bilinear_rgba8(
    width_px: u32,
    height_px: u32,
    image: &[u32],
    u_px: f32,
    v_px: f32,
    gain: f32,
) -> [f32; 3] {
    let (w, h) = (i64::from(width_px).max(1), i64::from(height_px).max(1));
    let (x0f, y0f) = (u_px.floor(), v_px.floor());
    let (fx, fy) = (u_px - x0f, v_px - y0f);
    let (x0, y0) = (x0f as i64, y0f as i64);
    let at = |x: i64, y: i64| {
        let px = image.get((y.clamp(0, h - 1) * w + x.clamp(0, w - 1)) as usize).copied().unwrap_or(0);
        [px & 0xFF, (px >> 8) & 0xFF, (px >> 16) & 0xFF].map(|c| c as f32)
    };
    let (x1, y1) = (x0.saturating_add(1), y0.saturating_add(1));
    let (a, b, c, d) = (at(x0, y0), at(x1, y0), at(x0, y1), at(x1, y1));
    [0, 1, 2].map(|k| {
        let top = a[k] + (b[k] - a[k]) * fx;
        let bottom = c[k] + (d[k] - c[k]) * fx;
        (top + (bottom - top) * fy) * gain
    })
}
