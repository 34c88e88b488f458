// Shared by splat_depth and splat_depth_index (prepended to each): the projected point layout, the
// pixel square a point covers and the depth it writes there.

// Keep in sync with src/kernels/project_points.rs (ProjectedPoint, 16 bytes).
struct ProjectedPoint {
    u_px: f32,
    v_px: f32,
    depth_m: f32,
    code: u32,
}

// The inclusive pixel box (x0, x1, y0, y1) of the (2r+1)^2 square around the pixel whose centre is
// nearest (u, v) (pixel centres at integers, OpenCV convention), clipped to the w x h map. Points
// with a projection code, or a depth that is not positive and finite, get an empty box (x0 > x1):
// only positive finite f32 depths have bit patterns that order like their values.
fn splat_footprint(p: ProjectedPoint, radius_px: u32, width_px: u32, height_px: u32) -> vec4<i32> {
    if (p.code != 0u || !(p.depth_m > 0.0 && p.depth_m <= 3.4028235e38)) {
        return vec4<i32>(0, -1, 0, -1);
    }
    let cu = i32(floor(p.u_px + 0.5));
    let cv = i32(floor(p.v_px + 0.5));
    let r = i32(radius_px);
    return vec4<i32>(max(cu - r, 0), min(cu + r, i32(width_px) - 1), max(cv - r, 0), min(cv + r, i32(height_px) - 1));
}


// The pixel whose centre is nearest (u, v) (the square's centre before clipping).
fn splat_centre(p: ProjectedPoint) -> vec2<i32> {
    return vec2<i32>(i32(floor(p.u_px + 0.5)), i32(floor(p.v_px + 0.5)));
}

// Sloped splat: at pixel offset (dx, dy) from its centre a point writes
// (depth * growth[|dx|]) * growth[|dy|], in that order, growth[k] = f32(1 + g k) from the host
// (g = tan(max incidence) / focal length in pixels): a surface seen up to that incidence angle from
// its normal changes depth by about depth * g per pixel, so its own splat does not hide it (the
// visibility test's tolerance then scales with range and incidence). growth = 1 everywhere gives
// the flat splat. Two products and no sum, so no fused multiply-add can change the bits.
fn grown_depth(depth_m: f32, growth_x: f32, growth_y: f32) -> f32 {
    return (depth_m * growth_x) * growth_y;
}
