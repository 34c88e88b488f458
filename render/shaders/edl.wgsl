// Eye-dome lighting: a full-screen pass that darkens each covered pixel by how much nearer its
// 8 neighbours are, in log2 of the linear depth (Boucheny 2009; Potree's form).
// Keep in sync with render/src/pod.rs (EdlUniforms).

struct EdlUniforms {
    view_from_clip: mat4x4<f32>,
    strength: f32,
    radius_px: f32,
    _pad: vec2<f32>,
}

@group(0) @binding(0) var<uniform> u: EdlUniforms;
@group(0) @binding(1) var color_tex: texture_2d<f32>;
@group(0) @binding(2) var depth_tex: texture_depth_2d;

@vertex
fn vs_main(@builtin(vertex_index) vertex_index: u32) -> @builtin(position) vec4<f32> {
    // One triangle covering the screen.
    let x = f32((vertex_index << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(vertex_index & 2u) * 2.0 - 1.0;
    return vec4<f32>(x, y, 0.0, 1.0);
}

// log2 of the distance along the view direction for a stored depth in [0, 1).
fn log_depth(d: f32) -> f32 {
    let p = u.view_from_clip * vec4<f32>(0.0, 0.0, d, 1.0);
    return log2(max(-p.z / p.w, 1e-6));
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let size = vec2<i32>(textureDimensions(color_tex));
    let xy = vec2<i32>(frag.xy);
    let color = textureLoad(color_tex, xy, 0);
    let d = textureLoad(depth_tex, xy, 0);
    if d >= 1.0 {
        return color;
    }
    let centre = log_depth(d);
    var sum = 0.0;
    for (var k = 0; k < 8; k++) {
        let angle = f32(k) * 0.785398163;
        let offset = vec2<i32>(round(vec2<f32>(cos(angle), sin(angle)) * u.radius_px));
        let n = xy + offset;
        if n.x < 0 || n.y < 0 || n.x >= size.x || n.y >= size.y {
            continue;
        }
        let dn = textureLoad(depth_tex, n, 0);
        if dn < 1.0 {
            sum += max(0.0, centre - log_depth(dn));
        }
    }
    let shade = exp(-u.strength * 300.0 * sum / 8.0);
    return vec4<f32>(color.rgb * shade, color.a);
}
