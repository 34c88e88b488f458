// splat_depth: projected points -> per-pixel nearest depth (z-buffer), one invocation per point.
// Each point whose projection code is 0 writes its (sloped, see grown_depth) depth into the (2r+1)^2
// pixel square around its pixel with atomicMin on the f32 bit pattern: positive finite f32 bits order like the values, so
// the u32 minimum is the nearest depth, whatever the invocation order (deterministic).
// The buffer is pre-filled with u32::MAX (a NaN pattern above every positive float) = "no point".
// CPU twin: src/cpu/splat_depth.rs (same pixel arithmetic, same order).

// Keep in sync with src/kernels/splat_depth.rs (SplatParams, 160 bytes).
struct SplatParams {
    width_px: u32,
    height_px: u32,
    splat_radius_px: u32,
    point_count: u32,
    // growth[k] for pixel offset k = 0..=32 at growth[k / 4][k % 4] (see grown_depth).
    growth: array<vec4<f32>, 9>,
}

fn growth_at(k: i32) -> f32 {
    return params.growth[u32(k) / 4u][u32(k) % 4u];
}

// ProjectedPoint and splat_footprint: shaders/shared/splat_footprint.wgsl (prepended).

@group(0) @binding(0) var<uniform> params: SplatParams;
@group(0) @binding(1) var<storage, read> projected: array<ProjectedPoint>;
// Row-major width_px * height_px depth bits.
@group(0) @binding(2) var<storage, read_write> depth_bits: array<atomic<u32>>;

@compute @workgroup_size(256)
fn splat_depth(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.point_count) {
        return;
    }
    let p = projected[i];
    let b = splat_footprint(p, params.splat_radius_px, params.width_px, params.height_px);
    let c = splat_centre(p);
    for (var y = b.z; y <= b.w; y = y + 1) {
        let gy = growth_at(abs(y - c.y));
        for (var x = b.x; x <= b.y; x = x + 1) {
            let bits = bitcast<u32>(grown_depth(p.depth_m, growth_at(abs(x - c.x)), gy));
            atomicMin(&depth_bits[u32(y) * params.width_px + u32(x)], bits);
        }
    }
}
