// icp_reduce_partials: one workgroup sums icp_reduce's per-block partials into the iteration's packed
// sums (shared/icp_sums_tree.wgsl, prepended): lane l adds blocks l, l + 64, l + 128, ... in order,
// then the lanes are tree-reduced. Fixed order, no atomics: bit-identical run to run.
// CPU twin: src/cpu/icp_reduce_partials.rs.

// Keep in sync with src/kernels/icp_reduce_partials.rs (PartialsParams).
struct PartialsParams {
    partial_count: u32,
    pad0: u32,
    pad1: u32,
    pad2: u32,
}

@group(0) @binding(0) var<uniform> params: PartialsParams;
// SUMS_WORDS words per block, as icp_reduce wrote them.
@group(0) @binding(1) var<storage, read> partials: array<u32>;
// The packed sums (SUMS_WORDS words).
@group(0) @binding(2) var<storage, read_write> sums: array<u32>;

@compute @workgroup_size(64)
fn icp_reduce_partials(@builtin(local_invocation_index) lane: u32) {
    for (var c = 0u; c < SUM_FLOATS; c++) {
        var acc = 0.0;
        for (var b = lane; b < params.partial_count; b += SUMS_LANES) {
            acc += bitcast<f32>(partials[b * SUMS_WORDS + c]);
        }
        tree[c * SUMS_LANES + lane] = acc;
    }
    var count = 0u;
    for (var b = lane; b < params.partial_count; b += SUMS_LANES) {
        count += partials[b * SUMS_WORDS + SUM_FLOATS];
    }
    tree_count[lane] = count;
    tree_reduce(lane);
    if (lane == 0u) {
        for (var c = 0u; c < SUM_FLOATS; c++) {
            sums[c] = bitcast<u32>(tree[c * SUMS_LANES]);
        }
        sums[SUM_FLOATS] = tree_count[0];
    }
}
