// nn_voxel_hash: nearest target point within a radius for each query, by a 27-cell scan of a voxel
// hash (shared/voxel_hash_search.wgsl, prepended). Target tables are uploaded once and stay resident.
// CPU twin: src/cpu/nn_voxel_hash.rs (same loops, same f32 arithmetic).

// Keep in sync with src/kernels/nn_voxel_hash.rs (NnHit). No neighbour: index 0xFFFFFFFF, distance 3.4e38.
struct NnHit {
    index: u32,
    distance_sq_m2: f32,
}

@group(0) @binding(0) var<uniform> params: NnParams;
@group(0) @binding(1) var<storage, read> slots: array<NnSlot>;
// Target points sorted by cell, local-origin metres (w unused).
@group(0) @binding(2) var<storage, read> points: array<vec4<f32>>;
// Original target index of each sorted point.
@group(0) @binding(3) var<storage, read> indices: array<u32>;
// Queries, local-origin metres; w = 1 for a valid query, 0 to skip.
@group(0) @binding(4) var<storage, read> queries: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read_write> hits: array<NnHit>;

@compute @workgroup_size(256)
fn nn_voxel_hash(@builtin(global_invocation_id) gid: vec3<u32>) {
    let qi = gid.x;
    if (qi >= params.query_count) {
        return;
    }
    let q = queries[qi];
    var hit = NnHit(NO_NEIGHBOUR, NO_NEIGHBOUR_DISTANCE_SQ_M2);
    if (q.w == 1.0) {
        let best = nearest_target(params, q.xyz);
        hit = NnHit(best.index, best.distance_sq_m2);
    }
    hits[qi] = hit;
}
