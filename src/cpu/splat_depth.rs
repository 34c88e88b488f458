//! CPU twin of shaders/splat_depth.wgsl: the same pixel arithmetic, atomic min over `AtomicU32`s.

use std::sync::atomic::{AtomicU32, Ordering};

use rayon::prelude::*;

use crate::kernels::project_points::ProjectedPoint;
use crate::kernels::splat_depth::{SplatParams, EMPTY_DEPTH_BITS};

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

fn splat_one(params: &SplatParams, p: &ProjectedPoint, depth_bits: &[AtomicU32]) {
    if p.code != 0 || !(p.depth_m > 0.0 && p.depth_m <= f32::MAX) {
        return;
    }
    // `as i32` saturates where WGSL's i32() clamps: same result for any pixel that can be in range.
    let cu = (p.u_px + 0.5).floor() as i32;
    let cv = (p.v_px + 0.5).floor() as i32;
    let r = params.splat_radius_px as i32;
    let (w, h) = (params.width_px as i32, params.height_px as i32);
    let bits = p.depth_m.to_bits();
    let (y0, y1) = ((cv.saturating_sub(r)).max(0), (cv.saturating_add(r)).min(h - 1));
    let (x0, x1) = ((cu.saturating_sub(r)).max(0), (cu.saturating_add(r)).min(w - 1));
    for y in y0..=y1 {
        let row = y as usize * params.width_px as usize;
        for x in x0..=x1 {
            if let Some(cell) = depth_bits.get(row + x as usize) {
                cell.fetch_min(bits, Ordering::Relaxed);
            }
        }
    }
}
