// Include-only (prepended by src/gpu/shaders.rs): the radius-bounded nearest target point by a 27-cell
// scan of a voxel hash (open addressing, linear probing). Read by nn_voxel_hash and icp_reduce.
// The including kernel declares, at module scope and read-only in storage:
//   slots: array<NnSlot>, points: array<vec4<f32>> (sorted by cell), indices: array<u32>.
// CPU twin: `nearest_sorted` in src/cpu/nn_voxel_hash.rs (same loops, same f32 arithmetic).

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

const NO_NEIGHBOUR: u32 = 0xFFFFFFFFu;
const NO_NEIGHBOUR_DISTANCE_SQ_M2: f32 = 3.4e38;

// The nearest target: original index (NO_NEIGHBOUR when none), position in the sorted tables, distance.
struct NearestTarget {
    index: u32,
    sorted: u32,
    distance_sq_m2: f32,
}

// Teschner et al. 2003, eq. 1 (wrapping u32 products).
fn cell_hash(k: vec3<i32>) -> u32 {
    return (bitcast<u32>(k.x) * 73856093u) ^ (bitcast<u32>(k.y) * 19349663u) ^ (bitcast<u32>(k.z) * 83492791u);
}

// Nearest target point to local query q with squared distance <= grid.radius_sq_m2; ties go to the
// smaller original index. The caller keeps |q| * inv_cell far from the i32 range.
fn nearest_target(grid: NnParams, q: vec3<f32>) -> NearestTarget {
    var best = NearestTarget(NO_NEIGHBOUR, NO_NEIGHBOUR, NO_NEIGHBOUR_DISTANCE_SQ_M2);
    let s = q * grid.inv_cell_per_m;
    let centre = vec3<i32>(i32(floor(s.x)), i32(floor(s.y)), i32(floor(s.z)));
    for (var dx = -1; dx <= 1; dx++) {
        for (var dy = -1; dy <= 1; dy++) {
            for (var dz = -1; dz <= 1; dz++) {
                let key = centre + vec3<i32>(dx, dy, dz);
                var slot = cell_hash(key) & grid.mask;
                // At most mask + 1 probes; the table is at most half full.
                for (var probe = 0u; probe <= grid.mask; probe++) {
                    let e = slots[slot];
                    if (e.count == 0u) {
                        break;
                    }
                    if (e.kx == key.x && e.ky == key.y && e.kz == key.z) {
                        for (var k = e.start; k < e.start + e.count; k++) {
                            let d = q - points[k].xyz;
                            let d_sq = d.x * d.x + d.y * d.y + d.z * d.z;
                            let index = indices[k];
                            if (d_sq <= grid.radius_sq_m2 && (d_sq < best.distance_sq_m2 || (d_sq == best.distance_sq_m2 && index < best.index))) {
                                best = NearestTarget(index, k, d_sq);
                            }
                        }
                        break;
                    }
                    slot = (slot + 1u) & grid.mask;
                }
            }
        }
    }
    return best;
}
