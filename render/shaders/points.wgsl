// Points as instanced screen-space quads with a fixed size in pixels, depth-tested.
// Keep in sync with render/src/pod.rs (PointUniforms, PointInstance).

struct PointUniforms {
    clip_from_world: mat4x4<f32>,
    viewport_px: vec2<f32>,
    point_size_px: f32,
    color_mode: u32,
    scalar_min: f32,
    scalar_inv_range: f32,
    round_points: u32,
    _pad: u32,
    uniform_color: vec4<f32>,
    lut: array<vec4<f32>, 256>,
}

@group(0) @binding(0) var<uniform> u: PointUniforms;

struct VsOut {
    @builtin(position) position: vec4<f32>,
    @location(0) color: vec4<f32>,
    @location(1) corner: vec2<f32>,
}

// Nearest table entry; mirrors table_index in render/src/colormap.rs.
fn lut_index(value: f32) -> u32 {
    let t = clamp((value - u.scalar_min) * u.scalar_inv_range, 0.0, 1.0);
    return min(u32(t * 255.0 + 0.5), 255u);
}

@vertex
fn vs_main(
    @builtin(vertex_index) vertex_index: u32,
    @location(0) position: vec3<f32>,
    @location(1) value: u32,
) -> VsOut {
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(-1.0, 1.0),
    );
    let corner = corners[vertex_index % 6u];
    var clip = u.clip_from_world * vec4<f32>(position, 1.0);
    if clip.w <= 0.0 {
        // Behind the eye: move outside the clip volume.
        clip = vec4<f32>(2.0, 2.0, 2.0, 1.0);
    } else {
        // Half the quad in NDC is size_px / viewport_px (NDC spans 2 across the viewport).
        let half_ndc = vec2<f32>(u.point_size_px) / u.viewport_px;
        clip = vec4<f32>(clip.xy + corner * half_ndc * clip.w, clip.z, clip.w);
    }
    var color = u.uniform_color;
    if u.color_mode == 1u {
        color = unpack4x8unorm(value);
    } else if u.color_mode == 2u {
        color = u.lut[lut_index(bitcast<f32>(value))];
    }
    var out: VsOut;
    out.position = clip;
    out.color = color;
    out.corner = corner;
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    if u.round_points != 0u && dot(in.corner, in.corner) > 1.0 {
        discard;
    }
    return in.color;
}
