//! CPU twin of shaders/splat_depth_index.wgsl: splat_depth's pixel arithmetic, `AtomicU64::fetch_min`.

use std::sync::atomic::{AtomicU64, Ordering};

use rayon::prelude::*;

use crate::kernels::project_points::ProjectedPoint;
use crate::kernels::splat_depth_index::{depth_index_key, SplatIndexParams, EMPTY_DEPTH_INDEX};

/// Points per rayon task.
const POINTS_PER_TASK: usize = 16 * 1024;

/// Splat `projected` (point i has index `params.first_index + i`) into `keys` (row-major
/// `width_px * height_px`, pre-filled by the caller, normally with [`EMPTY_DEPTH_INDEX`]). The
/// minimum is order-independent, so the keys are the same whatever the thread count.
pub fn splat_depth_index(params: &SplatIndexParams, projected: &[ProjectedPoint], keys: &[AtomicU64]) {
    projected.par_chunks(POINTS_PER_TASK).enumerate().for_each(|(task, pts)| {
        for (k, p) in pts.iter().enumerate() {
            let index = params.first_index.wrapping_add((task * POINTS_PER_TASK + k) as u32);
            splat_one(params, p, index, keys);
        }
    });
}

/// A new map filled with [`EMPTY_DEPTH_INDEX`].
pub fn empty_depth_index(params: &SplatIndexParams) -> Vec<AtomicU64> {
    let pixels = params.width_px as usize * params.height_px as usize;
    (0..pixels).map(|_| AtomicU64::new(EMPTY_DEPTH_INDEX)).collect()
}

fn splat_one(params: &SplatIndexParams, p: &ProjectedPoint, index: u32, keys: &[AtomicU64]) {
    if p.code != 0 || !(p.depth_m > 0.0 && p.depth_m <= f32::MAX) {
        return;
    }
    // `as i32` saturates where WGSL's i32() clamps: same result for any pixel that can be in range.
    let cu = (p.u_px + 0.5).floor() as i32;
    let cv = (p.v_px + 0.5).floor() as i32;
    let r = params.splat_radius_px as i32;
    let (w, h) = (params.width_px as i32, params.height_px as i32);
    let key = depth_index_key(p.depth_m, index);
    let (y0, y1) = ((cv.saturating_sub(r)).max(0), (cv.saturating_add(r)).min(h - 1));
    let (x0, x1) = ((cu.saturating_sub(r)).max(0), (cu.saturating_add(r)).min(w - 1));
    for y in y0..=y1 {
        let row = y as usize * params.width_px as usize;
        for x in x0..=x1 {
            if let Some(cell) = keys.get(row + x as usize) {
                cell.fetch_min(key, Ordering::Relaxed);
            }
        }
    }
}
