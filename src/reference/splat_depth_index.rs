//! Serial oracle for splat_depth_index: per pixel the nearest f64 depth, ties to the lowest index,
//! compared as (depth, index) pairs, no atomics and no bit tricks.

use crate::kernels::project_points::ProjectedPoint;
use crate::kernels::splat_depth_index::{SplatIndexParams, EMPTY_DEPTH_INDEX};

/// Serial splat of already-projected points (point i has index `params.first_index + i`): each
/// pixel of a point's square keeps the (depth, index) pair that is smaller, depth first. Returns the
/// kernel's key layout (depth bits << 32 | index) so the result must equal it bit for bit.
pub fn splat_depth_index(params: &SplatIndexParams, projected: &[ProjectedPoint]) -> Vec<u64> {
    let (w, h) = (i64::from(params.width_px), i64::from(params.height_px));
    let r = i64::from(params.splat_radius_px);
    let mut best: Vec<Option<(f64, u32, f32)>> = vec![None; (w * h) as usize];
    for (i, p) in projected.iter().enumerate() {
        let depth = f64::from(p.depth_m);
        if p.code != 0 || !(depth > 0.0 && p.depth_m.is_finite()) {
            continue;
        }
        let index = params.first_index + i as u32;
        let (cu, cv) = ((f64::from(p.u_px) + 0.5).floor() as i64, (f64::from(p.v_px) + 0.5).floor() as i64);
        for y in (cv - r).max(0)..=(cv + r).min(h - 1) {
            for x in (cu - r).max(0)..=(cu + r).min(w - 1) {
                // The sloped depth is f32 by definition (the key holds f32 bits), as the kernel writes it.
                let g = |k: i64| params.growth.as_flattened().get(k.unsigned_abs() as usize).copied().unwrap_or(1.0);
                let written = (p.depth_m * g(x - cu)) * g(y - cv);
                let depth = f64::from(written);
                let cell = &mut best[(y * w + x) as usize];
                let nearer = cell.is_none_or(|(d, k, _)| depth < d || (depth == d && index < k));
                if nearer {
                    *cell = Some((depth, index, written));
                }
            }
        }
    }
    best.iter()
        .map(|c| c.map_or(EMPTY_DEPTH_INDEX, |(_, index, d)| u64::from(d.to_bits()) << 32 | u64::from(index)))
        .collect()
}
