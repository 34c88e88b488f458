// icp_reduce: one ICP iteration on resident clouds. Each invocation moves one source point, finds its
// nearest target within the correspondence distance (shared/voxel_hash_search.wgsl), adds its
// point-to-plane row or point-to-point terms (shared/icp_sums_tree.wgsl) and the workgroup's 64 lanes
// are tree-reduced into one partial per block of 64 source points; icp_reduce_partials sums those.
// CPU twin: src/cpu/icp_reduce.rs (same blocks, same f32 arithmetic, same tree).

// Keep in sync with src/kernels/icp_reduce.rs (IcpParams). Written once per iteration. The rotation
// and the anchor come as f32 pairs hi + lo (lo = f32(value - hi)): rounding them to one f32 would shift
// every point the same way (~3e-8 relative), a bias the iterations could not average out.
struct IcpParams {
    // Columns of the rotation target_from_source (w unused).
    rotation_col0: vec4<f32>,
    rotation_col1: vec4<f32>,
    rotation_col2: vec4<f32>,
    rotation_lo_col0: vec4<f32>,
    rotation_lo_col1: vec4<f32>,
    rotation_lo_col2: vec4<f32>,
    // The anchor (moved source centroid) in target-local metres (w unused).
    anchor_local: vec4<f32>,
    anchor_local_lo: vec4<f32>,
    grid: NnParams,
    // 0 point-to-plane, 1 point-to-point, 2 point-to-point with its J^T J (IcpReduceMode).
    mode: u32,
    use_huber: u32,
    huber_delta_m: f32,
    pad: u32,
}

// Keep in sync with src/kernels/icp_reduce.rs (IcpChunk). One per resident source chunk.
struct IcpChunk {
    point_count: u32,
    // Partial of this chunk's first block; chunks hold whole blocks, so blocks number the whole cloud.
    first_block: u32,
    pad0: u32,
    pad1: u32,
}

@group(0) @binding(0) var<uniform> params: IcpParams;
@group(0) @binding(1) var<storage, read> slots: array<NnSlot>;
// Target points sorted by cell, target-local metres (w unused).
@group(0) @binding(2) var<storage, read> points: array<vec4<f32>>;
// Original target index of each sorted point.
@group(0) @binding(3) var<storage, read> indices: array<u32>;
// Target unit normals in the sorted order; w = 1 valid, 0 none.
@group(0) @binding(4) var<storage, read> normals: array<vec4<f32>>;
@group(0) @binding(5) var<uniform> chunk: IcpChunk;
// Source points minus the source centroid, source-frame metres; w = 1 valid, 0 skipped.
@group(0) @binding(6) var<storage, read> source: array<vec4<f32>>;
// SUMS_WORDS words per block (f32 bits, count last).
@group(0) @binding(7) var<storage, read_write> partials: array<u32>;
// Target index used for each source point of the chunk, NO_NEIGHBOUR when none.
@group(0) @binding(8) var<storage, read_write> correspondences: array<u32>;

const MODE_POINT_TO_PLANE: u32 = 0u;
const MODE_POINT_TO_POINT_WITH_JTJ: u32 = 2u;
// Moved points farther than this from the target's local origin are skipped (i32 cells stay in range).
const LOCAL_LIMIT_M: f32 = 1e6;

fn add(lane: u32, column: u32, x: f32) {
    tree[column * SUMS_LANES + lane] += x;
}

// IRLS weight of the Huber loss: 1 inside the threshold, delta / |r| outside.
fn huber_weight(residual_abs_m: f32) -> f32 {
    if (params.use_huber == 1u && residual_abs_m > params.huber_delta_m) {
        return params.huber_delta_m / residual_abs_m;
    }
    return 1.0;
}

// One row J = [p x n, n] (d r / d(omega, v) of r = n . (T p - q)): J^T W J += w J J^T, J^T W r += w J r.
fn add_row(lane: u32, p: vec3<f32>, n: vec3<f32>, r: f32, w: f32) {
    var jac = array<f32, 6>(p.y * n.z - p.z * n.y, p.z * n.x - p.x * n.z, p.x * n.y - p.y * n.x, n.x, n.y, n.z);
    var u = 0u;
    for (var i = 0u; i < 6u; i++) {
        let wi = w * jac[i];
        add(lane, SUM_JTR + i, wi * r);
        for (var j = i; j < 6u; j++) {
            add(lane, u, wi * jac[j]);
            u++;
        }
    }
}

// One correspondence: p = moved point - anchor, e = target point - moved point, n = target normal.
fn accumulate(lane: u32, p: vec3<f32>, e: vec3<f32>, n: vec3<f32>) {
    let e_sq = e.x * e.x + e.y * e.y + e.z * e.z;
    add(lane, SUM_SQ, e_sq);
    if (params.mode == MODE_POINT_TO_PLANE) {
        // Chen & Medioni: r = n . (T p - q) = -(n . e).
        let r = -(n.x * e.x + n.y * e.y + n.z * e.z);
        let w = huber_weight(abs(r));
        add(lane, SUM_WEIGHT, w);
        add_row(lane, p, n, r, w);
        return;
    }
    let w = huber_weight(sqrt(e_sq));
    add(lane, SUM_WEIGHT, w);
    let wp = w * p;
    var u = 0u;
    for (var i = 0u; i < 3u; i++) {
        add(lane, SUM_P + i, wp[i]);
        add(lane, SUM_E + i, w * e[i]);
        for (var j = 0u; j < 3u; j++) {
            if (j >= i) {
                add(lane, SUM_PP + u, wp[i] * p[j]);
                u++;
            }
            add(lane, SUM_PE + 3u * i + j, wp[i] * e[j]);
        }
    }
    if (params.mode == MODE_POINT_TO_POINT_WITH_JTJ) {
        // Point-to-point rows J_k = [p x e_k, e_k] with residual (T p - q)_k = -e_k (for J^T J only).
        add_row(lane, p, vec3<f32>(1.0, 0.0, 0.0), -e.x, w);
        add_row(lane, p, vec3<f32>(0.0, 1.0, 0.0), -e.y, w);
        add_row(lane, p, vec3<f32>(0.0, 0.0, 1.0), -e.z, w);
    }
}

@compute @workgroup_size(64)
fn icp_reduce(@builtin(local_invocation_index) lane: u32, @builtin(workgroup_id) wid: vec3<u32>) {
    for (var c = 0u; c < SUM_FLOATS; c++) {
        tree[c * SUMS_LANES + lane] = 0.0;
    }
    var count = 0u;
    let i = wid.x * SUMS_LANES + lane;
    if (i < chunk.point_count) {
        var used = NO_NEIGHBOUR;
        let s = source[i];
        if (s.w == 1.0) {
            // p = R (x - c): the source point about the anchor; moved = anchor + p, target-local.
            let p_hi = params.rotation_col0.xyz * s.x + params.rotation_col1.xyz * s.y + params.rotation_col2.xyz * s.z;
            let p_lo = params.rotation_lo_col0.xyz * s.x + params.rotation_lo_col1.xyz * s.y + params.rotation_lo_col2.xyz * s.z;
            let p = p_hi + p_lo;
            let moved = (params.anchor_local.xyz + p) + params.anchor_local_lo.xyz;
            if (all(abs(moved) < vec3<f32>(LOCAL_LIMIT_M))) {
                let best = nearest_target(params.grid, moved);
                if (best.index != NO_NEIGHBOUR) {
                    let n = normals[best.sorted];
                    if (params.mode != MODE_POINT_TO_PLANE || n.w == 1.0) {
                        used = best.index;
                        count = 1u;
                        accumulate(lane, p, points[best.sorted].xyz - moved, n.xyz);
                    }
                }
            }
        }
        correspondences[i] = used;
    }
    tree_count[lane] = count;
    tree_reduce(lane);
    if (lane == 0u) {
        let base = (chunk.first_block + wid.x) * SUMS_WORDS;
        for (var c = 0u; c < SUM_FLOATS; c++) {
            partials[base + c] = bitcast<u32>(tree[c * SUMS_LANES]);
        }
        partials[base + SUM_FLOATS] = tree_count[0];
    }
}
