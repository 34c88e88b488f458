//! The CPU depth map in O(points + pixels * r): nearest depth per centre pixel, then a separable
//! (2r+1) min filter that applies the sloped splat's growth per axis; bit-identical to the
//! `splat_depth` twin and kernel.

use std::sync::atomic::{AtomicU32, Ordering};

use rayon::prelude::*;

use crate::kernels::project_points::ProjectedPoint;
use crate::kernels::splat_depth::{SplatParams, EMPTY_DEPTH_BITS};

/// `bits` times `growth` as f32 bits ([`EMPTY_DEPTH_BITS`] stays empty).
fn grow(bits: u32, growth: f32) -> u32 {
    if bits == EMPTY_DEPTH_BITS {
        bits
    } else {
        (f32::from_bits(bits) * growth).to_bits()
    }
}

/// The map of `projected` under `params` (radius, growth; the point count is ignored) as depth
/// bits. The kernel writes `(d * g[|dx|]) * g[|dy|]` at offset (dx, dy); f32 rounding is monotonic
/// and the factors are positive, so `min_dy(min_dx(d * g[|dx|]) * g[|dy|])` is the same minimum:
/// a horizontal pass with the x factors, then a vertical one with the y factors, each over the
/// centre pixels padded by r so clipping matches. Order-independent, so thread-count independent.
pub fn splat_separable_bits(params: &SplatParams, projected: &[ProjectedPoint]) -> Vec<u32> {
    let (w, h, r) = (params.width_px as usize, params.height_px as usize, params.splat_radius_px as usize);
    let (pw, ph) = (w + 2 * r, h + 2 * r);
    let centres: Vec<AtomicU32> = (0..pw * ph).map(|_| AtomicU32::new(EMPTY_DEPTH_BITS)).collect();
    projected.par_chunks(16 * 1024).for_each(|pts| {
        // splat_footprint's validity test (code 0, positive finite depth), before clipping.
        for p in pts.iter().filter(|p| p.code == 0 && p.depth_m > 0.0 && p.depth_m <= f32::MAX) {
            let cu = i64::from((p.u_px + 0.5).floor() as i32) + r as i64;
            let cv = i64::from((p.v_px + 0.5).floor() as i32) + r as i64;
            if (0..pw as i64).contains(&cu) && (0..ph as i64).contains(&cv) {
                centres[cv as usize * pw + cu as usize].fetch_min(p.depth_m.to_bits(), Ordering::Relaxed);
            }
        }
    });
    let centres: Vec<u32> = centres.into_iter().map(AtomicU32::into_inner).collect();
    // growth[k] for the window position j = 0..=2r (offset |j - r|).
    let factors: Vec<f32> = (0..=2 * r).map(|j| params.growth_at(j.abs_diff(r) as u32)).collect();
    let flat = factors.iter().all(|&g| g == 1.0);
    // The window's minimum: bits of positive floats (and +inf) order like the values.
    let grown = |b: u32, j: usize| if flat { b } else { grow(b, factors[j]) };
    // Horizontal pass: padded row cv, output column x covers padded columns x..=x+2r.
    let mut rows = vec![EMPTY_DEPTH_BITS; ph * w];
    rows.par_chunks_mut(w).zip(centres.par_chunks(pw)).for_each(|(out, row)| {
        for (x, o) in out.iter_mut().enumerate() {
            let window = &row[x..=x + 2 * r];
            *o = window.iter().enumerate().map(|(j, &b)| grown(b, j)).min().unwrap_or(EMPTY_DEPTH_BITS);
        }
    });
    let mut bits = vec![EMPTY_DEPTH_BITS; w * h];
    bits.par_chunks_mut(w).enumerate().for_each(|(y, out)| {
        for (x, o) in out.iter_mut().enumerate() {
            *o = (0..=2 * r).map(|j| grown(rows[(y + j) * w + x], j)).min().unwrap_or(EMPTY_DEPTH_BITS);
        }
    });
    bits
}
