// visibility_sample: projected points + the image's depth map + the image -> per point a status
// code and, for visible points, the bilinear colour. One invocation per point.
//
// Status codes (keep in sync with src/kernels/visibility_sample.rs):
//   0 VISIBLE      in the image, pixel usable, not behind the depth map: rgb is set.
//   1 NOT_IN_IMAGE projection code != 0, or a non-finite u/v/depth, or a nearest pixel outside.
//   2 MASKED       the nearest pixel's alpha byte is 0 (the camera mask marks it unusable).
//   3 OCCLUDED     depth_test on and depth_m > nearest_m + (absolute_m + relative * depth_m),
//                  nearest_m = the depth map at the nearest pixel; an empty pixel (u32::MAX,
//                  EMPTY_DEPTH_BITS) hides nothing. The tolerance grows with the point's depth
//                  (LiDAR range noise, splat footprint on slanted surfaces, f32 rounding).
//   u32::MAX       not written (the output's sentinel).
// rgb is 0 unless VISIBLE. Tests are made in this order; the first that fails gives the code.
//
// Nearest pixel: floor(u + 0.5) in f32, as splat_depth writes it (pixel centres at integers).
// Bilinear colour: x0 = floor(u), fx = u - x0 (exact in f32), neighbours x0, x0 + 1 (rows alike)
// clamped to the image edges, top = a + (b - a) fx, bottom = c + (d - c) fx,
// rgb = (top + (bottom - top) fy) * gain: LoadedImage::sample_bilinear's arithmetic.
// CPU twin: src/cpu/visibility_sample.rs (same f32 arithmetic, same order).

// Keep in sync with src/kernels/visibility_sample.rs (VisibilityParams, 32 bytes).
struct VisibilityParams {
    width_px: u32,
    height_px: u32,
    tolerance_absolute_m: f32,
    tolerance_relative: f32,
    // Exposure gain multiplied into the sampled colour.
    gain: f32,
    // 0 = no occlusion test (depth_bits is not read).
    depth_test: u32,
    point_count: u32,
    // 1 = u32 depth bits per pixel (splat_depth); 2 = u64 depth|index keys (splat_depth_index), read
    // as two u32 words of which the second (the little-endian high word) holds the depth bits.
    depth_words_per_pixel: u32,
}

// Keep in sync with src/kernels/project_points.rs (ProjectedPoint, 16 bytes).
struct ProjectedPoint {
    u_px: f32,
    v_px: f32,
    depth_m: f32,
    code: u32,
}

// Keep in sync with src/kernels/visibility_sample.rs (VisibilitySample, 16 bytes; rgb = [f32; 3]).
struct VisibilitySample {
    r: f32,
    g: f32,
    b: f32,
    status: u32,
}

const STATUS_VISIBLE: u32 = 0u;
const STATUS_NOT_IN_IMAGE: u32 = 1u;
const STATUS_MASKED: u32 = 2u;
const STATUS_OCCLUDED: u32 = 3u;
const EMPTY_DEPTH_BITS: u32 = 0xFFFFFFFFu;

@group(0) @binding(0) var<uniform> params: VisibilityParams;
@group(0) @binding(1) var<storage, read> projected: array<ProjectedPoint>;
// Row-major width_px * height_px f32 depth bits from splat_depth (a 1-element dummy when
// depth_test = 0).
@group(0) @binding(2) var<storage, read> depth_bits: array<u32>;
// Row-major width_px * height_px pixels, packed r | g << 8 | b << 16 | a << 24; a = 0 is masked.
@group(0) @binding(3) var<storage, read> image_rgba: array<u32>;
@group(0) @binding(4) var<storage, read_write> samples: array<VisibilitySample>;

fn is_finite(x: f32) -> bool {
    return abs(x) <= 3.4028235e38;
}

fn rgb_at(x: i32, y: i32) -> vec3<f32> {
    let xc = u32(clamp(x, 0, i32(params.width_px) - 1));
    let yc = u32(clamp(y, 0, i32(params.height_px) - 1));
    let px = image_rgba[yc * params.width_px + xc];
    return vec3<f32>(f32(px & 0xFFu), f32((px >> 8u) & 0xFFu), f32((px >> 16u) & 0xFFu));
}

fn status_only(status: u32) -> VisibilitySample {
    return VisibilitySample(0.0, 0.0, 0.0, status);
}

@compute @workgroup_size(256)
fn visibility_sample(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.point_count) {
        return;
    }
    let p = projected[i];
    if (p.code != 0u || !(is_finite(p.u_px) && is_finite(p.v_px) && is_finite(p.depth_m))) {
        samples[i] = status_only(STATUS_NOT_IN_IMAGE);
        return;
    }
    let nx = floor(p.u_px + 0.5);
    let ny = floor(p.v_px + 0.5);
    if (!(nx >= 0.0 && ny >= 0.0 && nx < f32(params.width_px) && ny < f32(params.height_px))) {
        samples[i] = status_only(STATUS_NOT_IN_IMAGE);
        return;
    }
    let pixel = u32(ny) * params.width_px + u32(nx);
    if ((image_rgba[pixel] >> 24u) == 0u) {
        samples[i] = status_only(STATUS_MASKED);
        return;
    }
    if (params.depth_test != 0u) {
        let words = max(params.depth_words_per_pixel, 1u);
        let bits = depth_bits[pixel * words + words - 1u];
        if (bits != EMPTY_DEPTH_BITS) {
            let nearest_m = bitcast<f32>(bits);
            let tolerance_m = params.tolerance_absolute_m + params.tolerance_relative * p.depth_m;
            // Written as "not visible" so a NaN comparison counts as occluded.
            if (!(p.depth_m <= nearest_m + tolerance_m)) {
                samples[i] = status_only(STATUS_OCCLUDED);
                return;
            }
        }
    }
    let x0f = floor(p.u_px);
    let y0f = floor(p.v_px);
    let fx = p.u_px - x0f;
    let fy = p.v_px - y0f;
    let x0 = i32(x0f);
    let y0 = i32(y0f);
    let a = rgb_at(x0, y0);
    let b = rgb_at(x0 + 1, y0);
    let c = rgb_at(x0, y0 + 1);
    let d = rgb_at(x0 + 1, y0 + 1);
    let top = a + (b - a) * fx;
    let bottom = c + (d - c) * fx;
    let rgb = (top + (bottom - top) * fy) * params.gain;
    samples[i] = VisibilitySample(rgb.x, rgb.y, rgb.z, STATUS_VISIBLE);
}
