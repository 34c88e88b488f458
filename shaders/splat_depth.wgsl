// splat_depth: projected points -> per-pixel nearest depth (z-buffer), one invocation per point.
// Each point whose projection code is 0 writes its depth into the (2r+1)^2 pixel square around its
// pixel with atomicMin on the f32 bit pattern: positive finite f32 bits order like the values, so
// the u32 minimum is the nearest depth, whatever the invocation order (deterministic).
// The buffer is pre-filled with u32::MAX (a NaN pattern above every positive float) = "no point".
// CPU twin: src/cpu/splat_depth.rs (same pixel arithmetic, same order).

// Keep in sync with src/kernels/splat_depth.rs (SplatParams, 16 bytes).
struct SplatParams {
    width_px: u32,
    height_px: u32,
    splat_radius_px: u32,
    point_count: u32,
}

// Keep in sync with src/kernels/project_points.rs (ProjectedPoint, 16 bytes).
struct ProjectedPoint {
    u_px: f32,
    v_px: f32,
    depth_m: f32,
    code: u32,
}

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
    // Only positive finite depths: their bit patterns sort like the values.
    if (p.code != 0u || !(p.depth_m > 0.0 && p.depth_m <= 3.4028235e38)) {
        return;
    }
    // Pixel whose centre is nearest (pixel centres at integers, OpenCV convention).
    let cu = i32(floor(p.u_px + 0.5));
    let cv = i32(floor(p.v_px + 0.5));
    let r = i32(params.splat_radius_px);
    let w = i32(params.width_px);
    let h = i32(params.height_px);
    let bits = bitcast<u32>(p.depth_m);
    let y0 = max(cv - r, 0);
    let y1 = min(cv + r, h - 1);
    let x0 = max(cu - r, 0);
    let x1 = min(cu + r, w - 1);
    for (var y = y0; y <= y1; y = y + 1) {
        for (var x = x0; x <= x1; x = x + 1) {
            atomicMin(&depth_bits[u32(y) * params.width_px + u32(x)], bits);
        }
    }
}
