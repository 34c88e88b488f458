// project_points: local-origin points -> camera frame -> lens model -> pixel, with reject codes.
// One invocation per point. CPU twin: src/cpu/project_points.rs (same arithmetic, same order).

// Keep in sync with src/kernels/project_points.rs (ProjectParams, 144 bytes).
struct ProjectParams {
    camera_from_local: mat4x4<f32>,
    fx: f32, fy: f32, cx: f32, cy: f32,
    k1: f32, k2: f32, p1: f32, p2: f32,
    k3: f32, k4: f32, k5: f32, k6: f32,
    width_px: f32, height_px: f32, min_depth_m: f32, max_range_m: f32,
    max_normalized_radius: f32, model: u32, point_count: u32, _pad: u32,
}

// Keep in sync with src/kernels/project_points.rs (ProjectedPoint, 16 bytes).
struct ProjectedPoint {
    u_px: f32,
    v_px: f32,
    depth_m: f32,
    // 0 = projected; otherwise camera::RejectReason codes.
    code: u32,
}

const MODEL_PINHOLE: u32 = 0u;
const MODEL_FISHEYE: u32 = 1u;
const MODEL_EQUIRECTANGULAR: u32 = 2u;

const CODE_OK: u32 = 0u;
const CODE_BEHIND_CAMERA: u32 = 1u;
const CODE_OUTSIDE_IMAGE: u32 = 2u;
const CODE_BEYOND_RANGE: u32 = 3u;
const CODE_NON_FINITE: u32 = 4u;
const CODE_OUTSIDE_MODEL_DOMAIN: u32 = 5u;

const PI: f32 = 3.14159265358979;

@group(0) @binding(0) var<uniform> params: ProjectParams;
// xyz triplets relative to the job's local origin (never raw mapping-frame coordinates).
@group(0) @binding(1) var<storage, read> points_local: array<f32>;
@group(0) @binding(2) var<storage, read_write> projected: array<ProjectedPoint>;

fn is_finite(x: f32) -> bool {
    // NaN fails both comparisons; +-inf fails the magnitude bound.
    return abs(x) <= 3.4028235e38;
}

fn reject(code: u32, depth_m: f32) -> ProjectedPoint {
    return ProjectedPoint(-1.0, -1.0, depth_m, code);
}

@compute @workgroup_size(256)
fn project_points(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.point_count) {
        return;
    }
    let p_local = vec3<f32>(points_local[3u * i], points_local[3u * i + 1u], points_local[3u * i + 2u]);
    if (!(is_finite(p_local.x) && is_finite(p_local.y) && is_finite(p_local.z))) {
        projected[i] = reject(CODE_NON_FINITE, 0.0);
        return;
    }
    let m = params.camera_from_local;
    let p = (m * vec4<f32>(p_local, 1.0)).xyz;
    let range_m = length(p);
    var u: f32;
    var v: f32;
    var depth_m: f32;
    if (params.model == MODEL_EQUIRECTANGULAR) {
        depth_m = range_m;
        if (range_m < params.min_depth_m) {
            projected[i] = reject(CODE_BEHIND_CAMERA, depth_m);
            return;
        }
        if (range_m > params.max_range_m) {
            projected[i] = reject(CODE_BEYOND_RANGE, depth_m);
            return;
        }
        let lon = atan2(p.x, p.z);
        let lat = atan2(-p.y, sqrt(p.x * p.x + p.z * p.z));
        u = (lon / (2.0 * PI) + 0.5) * params.width_px - 0.5;
        v = (0.5 - lat / PI) * params.height_px - 0.5;
    } else {
        depth_m = p.z;
        if (p.z < params.min_depth_m) {
            projected[i] = reject(CODE_BEHIND_CAMERA, depth_m);
            return;
        }
        if (range_m > params.max_range_m) {
            projected[i] = reject(CODE_BEYOND_RANGE, depth_m);
            return;
        }
        let x = p.x / p.z;
        let y = p.y / p.z;
        let r2 = x * x + y * y;
        let r = sqrt(r2);
        if (r > params.max_normalized_radius) {
            projected[i] = reject(CODE_OUTSIDE_MODEL_DOMAIN, depth_m);
            return;
        }
        var xd: f32;
        var yd: f32;
        if (params.model == MODEL_FISHEYE) {
            // Kannala-Brandt as cv2.fisheye: theta_d = theta (1 + k1 t^2 + k2 t^4 + k3 t^6 + k4 t^8).
            let theta = atan(r);
            let t2 = theta * theta;
            let theta_d = theta * (1.0 + t2 * (params.k1 + t2 * (params.k2 + t2 * (params.k3 + t2 * params.k4))));
            var scale = 1.0;
            if (r > 1e-8) {
                scale = theta_d / r;
            }
            xd = x * scale;
            yd = y * scale;
        } else {
            // Brown-Conrady with the rational model, as cv2.projectPoints.
            let r4 = r2 * r2;
            let r6 = r4 * r2;
            let radial = (1.0 + params.k1 * r2 + params.k2 * r4 + params.k3 * r6)
                / (1.0 + params.k4 * r2 + params.k5 * r4 + params.k6 * r6);
            xd = x * radial + 2.0 * params.p1 * x * y + params.p2 * (r2 + 2.0 * x * x);
            yd = y * radial + params.p1 * (r2 + 2.0 * y * y) + 2.0 * params.p2 * x * y;
        }
        u = params.fx * xd + params.cx;
        v = params.fy * yd + params.cy;
    }
    if (!(u >= -0.5 && u < params.width_px - 0.5 && v >= -0.5 && v < params.height_px - 0.5)) {
        projected[i] = ProjectedPoint(u, v, depth_m, CODE_OUTSIDE_IMAGE);
        return;
    }
    projected[i] = ProjectedPoint(u, v, depth_m, CODE_OK);
}
