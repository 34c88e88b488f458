// nn_voxel_hash: nearest target point within a radius for each query, by a 27-cell scan of a voxel
// hash (open addressing, linear probing). Target tables are uploaded once and stay resident.
// CPU twin: src/cpu/nn_voxel_hash.rs (same loops, same f32 arithmetic).

// Keep in sync with src/kernels/nn_voxel_hash.rs (NnParams).
struct NnParams {
    inv_cell_per_m: f32,
    radius_sq_m2: f32,
    mask: u32,
    query_count: u32,
}

// Keep in sync with src/kernels/nn_voxel_hash.rs (NnSlot). count == 0 marks an empty slot.
struct NnSlot {
    kx: i32,
    ky: i32,
    kz: i32,
    start: u32,
    count: u32,
}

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

const NO_NEIGHBOUR: u32 = 0xFFFFFFFFu;

// Teschner et al. 2003, eq. 1 (wrapping u32 products).
fn cell_hash(k: vec3<i32>) -> u32 {
    return (bitcast<u32>(k.x) * 73856093u) ^ (bitcast<u32>(k.y) * 19349663u) ^ (bitcast<u32>(k.z) * 83492791u);
}

@compute @workgroup_size(256)
fn nn_voxel_hash(@builtin(global_invocation_id) gid: vec3<u32>) {
    let qi = gid.x;
    if (qi >= params.query_count) {
        return;
    }
    let q = queries[qi];
    var best_index = NO_NEIGHBOUR;
    var best_sq = 3.4e38;
    if (q.w == 1.0) {
        let s = q.xyz * params.inv_cell_per_m;
        let centre = vec3<i32>(i32(floor(s.x)), i32(floor(s.y)), i32(floor(s.z)));
        for (var dx = -1; dx <= 1; dx++) {
            for (var dy = -1; dy <= 1; dy++) {
                for (var dz = -1; dz <= 1; dz++) {
                    let key = centre + vec3<i32>(dx, dy, dz);
                    var slot = cell_hash(key) & params.mask;
                    // At most mask + 1 probes; the table is at most half full.
                    for (var probe = 0u; probe <= params.mask; probe++) {
                        let e = slots[slot];
                        if (e.count == 0u) {
                            break;
                        }
                        if (e.kx == key.x && e.ky == key.y && e.kz == key.z) {
                            for (var k = e.start; k < e.start + e.count; k++) {
                                let d = q.xyz - points[k].xyz;
                                let d_sq = d.x * d.x + d.y * d.y + d.z * d.z;
                                let index = indices[k];
                                if (d_sq <= params.radius_sq_m2 && (d_sq < best_sq || (d_sq == best_sq && index < best_index))) {
                                    best_sq = d_sq;
                                    best_index = index;
                                }
                            }
                            break;
                        }
                        slot = (slot + 1u) & params.mask;
                    }
                }
            }
        }
    }
    hits[qi] = NnHit(best_index, best_sq);
}
