//! CPU twin of shaders/splat_depth.wgsl: the same pixel arithmetic, atomic min over `AtomicU32`s.

use std::sync::atomic::{AtomicU32, Ordering};

use rayon::prelude::*;

use crate::kernels::project_points::ProjectedPoint;
use crate::kernels::splat_depth::{grown_depth, SplatParams, EMPTY_DEPTH_BITS};

/// Points per rayon task.
const POINTS_PER_TASK: usize = 16 * 1024;

/// Splat `projected` into `depth_bits` (row-major `width_px * height_px`, pre-filled by the caller,
/// normally with [`EMPTY_DEPTH_BITS`]). The minimum is order-independent, so the result is the same
/// bits whatever the thread count.
pub fn splat_depth(params: &SplatParams, projected: &[ProjectedPoint], depth_bits: &[AtomicU32]) {
    projected.par_chunks(POINTS_PER_TASK).for_each(|pts| {
        for p in pts {
            splat_one(params, p, depth_bits);
        }
    });
}

/// A new map filled with [`EMPTY_DEPTH_BITS`].
pub fn empty_depth_bits(params: &SplatParams) -> Vec<AtomicU32> {
    let pixels = params.width_px as usize * params.height_px as usize;
    (0..pixels).map(|_| AtomicU32::new(EMPTY_DEPTH_BITS)).collect()
}

/// Twin of shaders/shared/splat_footprint.wgsl: the inclusive pixel box `(x0, x1, y0, y1)` of the
/// `(2r+1)^2` square around the pixel nearest `(u, v)`, clipped to the `w x h` map; None for a
/// point with a projection code or a depth that is not positive and finite.
pub fn splat_footprint(p: &ProjectedPoint, radius_px: u32, width_px: u32, height_px: u32) -> Option<[i32; 4]> {
    if p.code != 0 || !(p.depth_m > 0.0 && p.depth_m <= f32::MAX) {
        return None;
    }
    // `as i32` saturates where WGSL's i32() clamps: same result for any pixel that can be in range.
    let cu = (p.u_px + 0.5).floor() as i32;
    let cv = (p.v_px + 0.5).floor() as i32;
    let r = radius_px as i32;
    let (w, h) = (width_px as i32, height_px as i32);
    Some([
        cu.saturating_sub(r).max(0),
        cu.saturating_add(r).min(w - 1),
        cv.saturating_sub(r).max(0),
        cv.saturating_add(r).min(h - 1),
    ])
}

/// Twin of shared/splat_footprint.wgsl `splat_centre`: the pixel nearest `(u, v)`.
pub fn splat_centre(p: &ProjectedPoint) -> (i32, i32) {
    ((p.u_px + 0.5).floor() as i32, (p.v_px + 0.5).floor() as i32)
}

fn splat_one(params: &SplatParams, p: &ProjectedPoint, depth_bits: &[AtomicU32]) {
    let Some([x0, x1, y0, y1]) = splat_footprint(p, params.splat_radius_px, params.width_px, params.height_px) else {
        return;
    };
    let (cu, cv) = splat_centre(p);
    for y in y0..=y1 {
        let row = y as usize * params.width_px as usize;
        let gy = params.growth_at(y.abs_diff(cv));
        for x in x0..=x1 {
            let bits = grown_depth(p.depth_m, params.growth_at(x.abs_diff(cu)), gy).to_bits();
            if let Some(cell) = depth_bits.get(row + x as usize) {
                cell.fetch_min(bits, Ordering::Relaxed);
            }
        }
    }
}
