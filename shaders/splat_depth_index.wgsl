// splat_depth_index: projected points -> per-pixel nearest (depth, point index), one invocation per
// point. As splat_depth (same pixels, same square, same sloped depth), but each pixel keeps the
// 64-bit key (f32 depth bits << 32) | point index with atomicMin: positive finite f32 bits order like the
// values, so the key's minimum is the nearest depth and, among equal depths, the lowest index -
// whatever the invocation order (deterministic). The key's high half equals splat_depth's map.
// The buffer is pre-filled with u64::MAX ("no point": high half = EMPTY_DEPTH_BITS).
// Needs SHADER_INT64 + SHADER_INT64_ATOMIC_MIN_MAX (naga: no `enable` directive; atomicMin on
// atomic<u64> in storage, result unused). CPU twin: src/cpu/splat_depth_index.rs.

// Keep in sync with src/kernels/splat_depth_index.rs (SplatIndexParams, 176 bytes).
struct SplatIndexParams {
    width_px: u32,
    height_px: u32,
    splat_radius_px: u32,
    point_count: u32,
    // Index of this dispatch's first point in the whole point list (chunks continue the count).
    first_index: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
    // growth[k] for pixel offset k = 0..=32 at growth[k / 4][k % 4] (see grown_depth).
    growth: array<vec4<f32>, 9>,
}

fn growth_at(k: i32) -> f32 {
    return params.growth[u32(k) / 4u][u32(k) % 4u];
}

// ProjectedPoint and splat_footprint: shaders/shared/splat_footprint.wgsl (prepended).

@group(0) @binding(0) var<uniform> params: SplatIndexParams;
@group(0) @binding(1) var<storage, read> projected: array<ProjectedPoint>;
// Row-major width_px * height_px keys.
@group(0) @binding(2) var<storage, read_write> depth_index: array<atomic<u64>>;

@compute @workgroup_size(256)
fn splat_depth_index(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.point_count) {
        return;
    }
    let p = projected[i];
    let b = splat_footprint(p, params.splat_radius_px, params.width_px, params.height_px);
    let c = splat_centre(p);
    let index = u64(params.first_index + i);
    for (var y = b.z; y <= b.w; y = y + 1) {
        let gy = growth_at(abs(y - c.y));
        for (var x = b.x; x <= b.y; x = x + 1) {
            let depth = grown_depth(p.depth_m, growth_at(abs(x - c.x)), gy);
            let key = (u64(bitcast<u32>(depth)) << 32u) | index;
            atomicMin(&depth_index[u32(y) * params.width_px + u32(x)], key);
        }
    }
}
