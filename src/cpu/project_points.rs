//! CPU twin of shaders/project_points.wgsl: the same f32 arithmetic in the same order, per point.

use glam::{Mat4, Vec3, Vec4Swizzles};
use rayon::prelude::*;

use crate::kernels::project_points::{ProjectParams, ProjectedPoint, MODEL_EQUIRECTANGULAR, MODEL_FISHEYE};

const CODE_OK: u32 = 0;
const CODE_BEHIND_CAMERA: u32 = 1;
const CODE_OUTSIDE_IMAGE: u32 = 2;
const CODE_BEYOND_RANGE: u32 = 3;
const CODE_NON_FINITE: u32 = 4;
const CODE_OUTSIDE_MODEL_DOMAIN: u32 = 5;

/// Points per rayon task: large enough to amortise scheduling, small enough to balance 2..64 cores.
const POINTS_PER_TASK: usize = 16 * 1024;

/// Project `points_local` (xyz triplets) into `projected` (one per point), as the kernel does.
pub fn project_points(params: &ProjectParams, points_local: &[f32], projected: &mut [ProjectedPoint]) {
    let camera_from_local = Mat4::from_cols_array_2d(&params.camera_from_local);
    projected.par_chunks_mut(POINTS_PER_TASK).zip(points_local.par_chunks(POINTS_PER_TASK * 3)).for_each(
        |(out, pts)| {
            for (o, p) in out.iter_mut().zip(pts.chunks_exact(3)) {
                *o = project_one(params, &camera_from_local, Vec3::new(p[0], p[1], p[2]));
            }
        },
    );
}

fn reject(code: u32, depth_m: f32) -> ProjectedPoint {
    ProjectedPoint { u_px: -1.0, v_px: -1.0, depth_m, code }
}

fn project_one(params: &ProjectParams, camera_from_local: &Mat4, p_local: Vec3) -> ProjectedPoint {
    if !p_local.is_finite() {
        return reject(CODE_NON_FINITE, 0.0);
    }
    let p = (*camera_from_local * p_local.extend(1.0)).xyz();
    let range_m = p.length();
    let (u, v, depth_m);
    if params.model == MODEL_EQUIRECTANGULAR {
        depth_m = range_m;
        if range_m < params.min_depth_m {
            return reject(CODE_BEHIND_CAMERA, depth_m);
        }
        if range_m > params.max_range_m {
            return reject(CODE_BEYOND_RANGE, depth_m);
        }
        let lon = p.x.atan2(p.z);
        let lat = (-p.y).atan2((p.x * p.x + p.z * p.z).sqrt());
        u = (lon / (2.0 * std::f32::consts::PI) + 0.5) * params.width_px - 0.5;
        v = (0.5 - lat / std::f32::consts::PI) * params.height_px - 0.5;
    } else {
        depth_m = p.z;
        if p.z < params.min_depth_m {
            return reject(CODE_BEHIND_CAMERA, depth_m);
        }
        if range_m > params.max_range_m {
            return reject(CODE_BEYOND_RANGE, depth_m);
        }
        let x = p.x / p.z;
        let y = p.y / p.z;
        let r2 = x * x + y * y;
        let r = r2.sqrt();
        if r > params.max_normalized_radius {
            return reject(CODE_OUTSIDE_MODEL_DOMAIN, depth_m);
        }
        let (xd, yd);
        if params.model == MODEL_FISHEYE {
            let theta = r.atan();
            let t2 = theta * theta;
            let theta_d = theta * (1.0 + t2 * (params.k1 + t2 * (params.k2 + t2 * (params.k3 + t2 * params.k4))));
            let scale = if r > 1e-8 { theta_d / r } else { 1.0 };
            xd = x * scale;
            yd = y * scale;
        } else {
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
    let inside = u >= -0.5 && u < params.width_px - 0.5 && v >= -0.5 && v < params.height_px - 0.5;
    ProjectedPoint { u_px: u, v_px: v, depth_m, code: if inside { CODE_OK } else { CODE_OUTSIDE_IMAGE } }
}
