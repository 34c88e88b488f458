//! CPU twin of `icp_reduce.wgsl` and `shared/icp_sums_tree.wgsl`: the same blocks of 64 source points,
//! the same per-point f32 arithmetic and the same lane tree, so it differs from the GPU only by f32
//! rounding (FMA contraction, division), never by summation order.

use rayon::prelude::*;

use super::nn_voxel_hash::nearest_sorted;
use crate::geometry::voxel_hash_layout::{NnVoxelHashTables, NO_NEIGHBOUR};
use crate::kernels::icp_reduce::{IcpParams, IcpReduceMode, IcpSums, SUMS_LANES, SUM_FLOATS};

/// Column offsets in the packed sums (shared/icp_sums_tree.wgsl).
const SUM_JTR: usize = 21;
const SUM_SQ: usize = 27;
const SUM_WEIGHT: usize = 28;
const SUM_P: usize = 29;
const SUM_E: usize = 32;
const SUM_PP: usize = 35;
const SUM_PE: usize = 41;
/// Moved points farther than this from the target's local origin are skipped (LOCAL_LIMIT_M).
const LOCAL_LIMIT_M: f32 = 1e6;

/// The 64 lanes of one workgroup: column values and correspondence counts.
pub struct Lanes {
    pub values: [[f32; SUM_FLOATS]; SUMS_LANES],
    pub counts: [u32; SUMS_LANES],
}

impl Lanes {
    /// All lanes zero (the shader's initialisation).
    pub fn zero() -> Self {
        Self { values: [[0.0; SUM_FLOATS]; SUMS_LANES], counts: [0; SUMS_LANES] }
    }
}

/// `tree_reduce`: at stride 32, 16, ..., 1 lane `l < stride` adds lane `l + stride`; lane 0's result.
pub fn tree_reduce(lanes: &mut Lanes) -> IcpSums {
    let mut stride = SUMS_LANES / 2;
    while stride > 0 {
        for lane in 0..stride {
            let upper = lanes.values[lane + stride];
            for (v, u) in lanes.values[lane].iter_mut().zip(upper) {
                *v += u;
            }
            lanes.counts[lane] += lanes.counts[lane + stride];
        }
        stride /= 2;
    }
    IcpSums::from_values(&lanes.values[0], lanes.counts[0])
}

/// What `icp_reduce` writes: one partial per block of 64 source points, and the target index used for
/// each source point (`u32::MAX` = none).
#[derive(Debug, Clone, PartialEq)]
pub struct IcpReduceOutput {
    pub partials: Vec<IcpSums>,
    pub correspondences: Vec<u32>,
}

fn huber_weight(params: &IcpParams, residual_abs_m: f32) -> f32 {
    if params.use_huber == 1 && residual_abs_m > params.huber_delta_m {
        params.huber_delta_m / residual_abs_m
    } else {
        1.0
    }
}

/// `add_row`: one row `J = [p x n, n]` with residual `r` and weight `w` into lane `v`.
fn add_row(v: &mut [f32; SUM_FLOATS], p: [f32; 3], n: [f32; 3], r: f32, w: f32) {
    let jac = [p[1] * n[2] - p[2] * n[1], p[2] * n[0] - p[0] * n[2], p[0] * n[1] - p[1] * n[0], n[0], n[1], n[2]];
    let mut u = 0;
    for i in 0..6 {
        let wi = w * jac[i];
        v[SUM_JTR + i] += wi * r;
        for &jac_j in &jac[i..] {
            v[u] += wi * jac_j;
            u += 1;
        }
    }
}

/// `accumulate`: one correspondence, `p` = moved point - anchor, `e` = target - moved point.
fn accumulate(v: &mut [f32; SUM_FLOATS], params: &IcpParams, p: [f32; 3], e: [f32; 3], n: [f32; 3]) {
    let e_sq = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
    v[SUM_SQ] += e_sq;
    if params.mode == IcpReduceMode::PointToPlane as u32 {
        let r = -(n[0] * e[0] + n[1] * e[1] + n[2] * e[2]);
        let w = huber_weight(params, r.abs());
        v[SUM_WEIGHT] += w;
        add_row(v, p, n, r, w);
        return;
    }
    let w = huber_weight(params, e_sq.sqrt());
    v[SUM_WEIGHT] += w;
    let wp = [w * p[0], w * p[1], w * p[2]];
    let mut u = 0;
    for i in 0..3 {
        v[SUM_P + i] += wp[i];
        v[SUM_E + i] += w * e[i];
        for j in 0..3 {
            if j >= i {
                v[SUM_PP + u] += wp[i] * p[j];
                u += 1;
            }
            v[SUM_PE + 3 * i + j] += wp[i] * e[j];
        }
    }
    if params.mode == IcpReduceMode::PointToPointWithJtj as u32 {
        add_row(v, p, [1.0, 0.0, 0.0], -e[0], w);
        add_row(v, p, [0.0, 1.0, 0.0], -e[1], w);
        add_row(v, p, [0.0, 0.0, 1.0], -e[2], w);
    }
}

/// `p = R x` with the rotation's hi and lo parts: `(R_hi x) + (R_lo x)`, the shader's order.
pub fn point_about_anchor(params: &IcpParams, s: [f32; 4]) -> [f32; 3] {
    let times = |[c0, c1, c2]: [[f32; 4]; 3], k: usize| c0[k] * s[0] + c1[k] * s[1] + c2[k] * s[2];
    std::array::from_fn(|k| times(params.rotation_cols, k) + times(params.rotation_lo_cols, k))
}

/// One invocation: source point `s` into lane `v`; returns the target index used.
fn point(
    tables: &NnVoxelHashTables,
    normals: &[[f32; 4]],
    params: &IcpParams,
    s: [f32; 4],
    v: &mut [f32; SUM_FLOATS],
) -> u32 {
    if s[3] != 1.0 {
        return NO_NEIGHBOUR;
    }
    let p = point_about_anchor(params, s);
    let (a, a_lo) = (params.anchor_local_m, params.anchor_local_lo_m);
    let moved: [f32; 3] = std::array::from_fn(|k| (a[k] + p[k]) + a_lo[k]);
    if !moved.iter().all(|m| m.abs() < LOCAL_LIMIT_M) {
        return NO_NEIGHBOUR;
    }
    let Some((index, sorted, _)) = nearest_sorted(tables, moved) else { return NO_NEIGHBOUR };
    let n = normals[sorted as usize];
    if params.mode == IcpReduceMode::PointToPlane as u32 && n[3] != 1.0 {
        return NO_NEIGHBOUR;
    }
    let q = tables.points_local[sorted as usize];
    accumulate(v, params, p, [q[0] - moved[0], q[1] - moved[1], q[2] - moved[2]], [n[0], n[1], n[2]]);
    index
}

/// The kernel over every block of `source_local` (source points minus the source centroid, w = 1
/// valid) against `tables` and `normals_sorted` (the tables' sorted order, w = 1 valid).
pub fn icp_reduce(
    tables: &NnVoxelHashTables,
    normals_sorted: &[[f32; 4]],
    source_local: &[[f32; 4]],
    params: &IcpParams,
) -> IcpReduceOutput {
    let blocks: Vec<(IcpSums, Vec<u32>)> = source_local
        .par_chunks(SUMS_LANES)
        .map(|block| {
            let mut lanes = Lanes::zero();
            let mut used = Vec::with_capacity(block.len());
            for (lane, &s) in block.iter().enumerate() {
                let index = point(tables, normals_sorted, params, s, &mut lanes.values[lane]);
                lanes.counts[lane] = u32::from(index != NO_NEIGHBOUR);
                used.push(index);
            }
            (tree_reduce(&mut lanes), used)
        })
        .collect();
    let mut out = IcpReduceOutput { partials: Vec::with_capacity(blocks.len()), correspondences: Vec::new() };
    for (partial, used) in blocks {
        out.partials.push(partial);
        out.correspondences.extend(used);
    }
    out
}
