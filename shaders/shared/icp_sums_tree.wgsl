// Include-only (prepended by src/gpu/shaders.rs): the packed ICP sums and their deterministic
// workgroup tree reduction, shared by icp_reduce and icp_reduce_partials.
// CPU twin: `tree_reduce` in src/cpu/icp_reduce.rs (same lanes, same strides, same order).
//
// Packed sums (keep in sync with src/kernels/icp_reduce.rs, IcpSums), all about the anchor a (the moved
// source centroid), p = moved source point - a, e = matched target point - moved source point:
//   [0, 21)  J^T W J upper triangle, row-major (i <= j)     [21, 27) J^T W r
//   27       sum |q - T p|^2                                 28       sum w
//   [29, 32) sum w p                                         [32, 35) sum w e
//   [35, 41) sum w p p^T upper triangle (i <= j)             [41, 50) sum w p e^T, row-major
//   50       correspondence count (u32)
// Horn's sums are sum w q = sum w p + sum w e and sum w p q^T = sum w p p^T + sum w p e^T: the
// large symmetric part and the small residual part are kept apart so f32 does not blur the rotation.

const SUMS_LANES: u32 = 64u;
const SUM_FLOATS: u32 = 50u;
const SUMS_WORDS: u32 = 51u;
const SUM_JTR: u32 = 21u;
const SUM_SQ: u32 = 27u;
const SUM_WEIGHT: u32 = 28u;
const SUM_P: u32 = 29u;
const SUM_E: u32 = 32u;
const SUM_PP: u32 = 35u;
const SUM_PE: u32 = 41u;

// Column-major lanes: tree[column * SUMS_LANES + lane]; 3200 = SUM_FLOATS * SUMS_LANES (12.5 KiB).
var<workgroup> tree: array<f32, 3200>;
var<workgroup> tree_count: array<u32, 64>;

// Pairwise sum of the 64 lanes into lane 0: at stride 32, 16, ..., 1 lane l < stride adds lane
// l + stride. The order is fixed by the lane numbers, so the result does not depend on scheduling.
fn tree_reduce(lane: u32) {
    for (var stride = SUMS_LANES / 2u; stride > 0u; stride = stride / 2u) {
        workgroupBarrier();
        if (lane < stride) {
            for (var c = 0u; c < SUM_FLOATS; c++) {
                tree[c * SUMS_LANES + lane] += tree[c * SUMS_LANES + lane + stride];
            }
            tree_count[lane] += tree_count[lane + stride];
        }
    }
}
