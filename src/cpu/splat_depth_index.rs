//! CPU twin of shaders/splat_depth_index.wgsl: splat_depth's pixel arithmetic, `AtomicU64::fetch_min`.

use std::sync::atomic::{AtomicU64, Ordering};

use rayon::prelude::*;

use super::splat_depth::{splat_centre, splat_footprint};
use crate::kernels::project_points::ProjectedPoint;
use crate::kernels::splat_depth::{grown_depth, growth_at};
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
    let Some([x0, x1, y0, y1]) = splat_footprint(p, params.splat_radius_px, params.width_px, params.height_px) else {
        return;
    };
    let (cu, cv) = splat_centre(p);
    for y in y0..=y1 {
        let row = y as usize * params.width_px as usize;
        let gy = growth_at(&params.growth, y.abs_diff(cv));
        for x in x0..=x1 {
            let key = depth_index_key(grown_depth(p.depth_m, growth_at(&params.growth, x.abs_diff(cu)), gy), index);
            if let Some(cell) = keys.get(row + x as usize) {
                cell.fetch_min(key, Ordering::Relaxed);
            }
        }
    }
}
