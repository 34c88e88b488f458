//! Real KITTI object frames 000000..000002: Velodyne scans projected into image_2 through the KITTI
//! calib (camera 2 from Velodyne, P2 intrinsics) on the CPU twin and on the GPU kernel. Checked
//! against the raw KITTI formula `P2 * R0_rect * Tr_velo_to_cam * X` in plain f64 (parsed here, not
//! through georay), against the labelled 2D boxes, and GPU against CPU.

use std::path::Path;

use georay::camera::{BrownConrady, Camera, Intrinsics};
use georay::fusion::projection::project_world_points;
use georay::geometry::Pose;
use georay::gpu::GpuContext;
use georay::io::{read_image_info, read_kitti_bin};
use georay::kernels::project_points::{ProjectPointsPipeline, ProjectedPoint};
use georay::project::KittiCalib;
use glam::DVec3;

use crate::common::shared_data;

const FRAMES: [&str; 3] = ["000000", "000001", "000002"];
/// f32 pipeline vs the f64 KITTI formula. KITTI points are within 80 m of the camera (f32 steps
/// ~4e-6 m there); georay also re-orthonormalises the stored Tr rotation (off by ~1e-6).
const F32_VS_KITTI_F64_TOL_PX: f64 = 1e-2;
/// Depth (camera-2 z) vs the third component of `P2 * [X_rect; 1]`, metres.
const DEPTH_TOL_M: f64 = 1e-3;
/// GPU vs CPU twin: same f32 formulas, FMA contraction may differ.
const GPU_VS_CPU_TOL_PX: f64 = 5e-3;
/// A GPU/CPU code mismatch is allowed only this close to the image border (inside/outside flips).
const EDGE_TOL_PX: f64 = 1e-2;
/// The HDL-64E sees 360 degrees, camera 2 about 80: measured 15.5-17.6 % of the points land inside.
const MIN_INSIDE_FRACTION: f64 = 0.08;
const MAX_INSIDE_FRACTION: f64 = 0.30;
/// Points needed inside each usable labelled box: this many per square pixel of the 2D box, at least
/// [`MIN_POINTS_PER_BOX`]. The HDL-64E gives ~0.2 points/px^2 on a surface filling the box (one
/// column per px, one ring per ~5 px); measured 0.036 on the 8 m pedestrian (578 points) and
/// 0.013 on the dark 58 m car (10 points), whose boxes include background and glass.
const MIN_POINTS_PER_BOX_PX2: f64 = 0.005;
const MIN_POINTS_PER_BOX: usize = 5;
/// Depth window around a label's centre: half its longest horizontal side plus this margin.
const BOX_DEPTH_MARGIN_M: f64 = 2.0;
/// Labels used: not truncated beyond this fraction, occlusion 0 (visible) or 1 (partly occluded).
const MAX_TRUNCATION: f64 = 0.3;
const MAX_OCCLUSION: u32 = 1;

/// The raw KITTI object calib rows, parsed independently of georay.
struct RawCalib {
    p2: [[f64; 4]; 3],
    r0_rect: [[f64; 3]; 3],
    tr_velo_to_cam: [[f64; 4]; 3],
}

fn raw_calib(path: &Path) -> RawCalib {
    let text = std::fs::read_to_string(path).unwrap();
    let row = |key: &str| -> Vec<f64> {
        let line = text.lines().find(|l| l.starts_with(&format!("{key}:"))).unwrap_or_else(|| panic!("{key}"));
        line[key.len() + 1..].split_whitespace().map(|v| v.parse().unwrap()).collect()
    };
    let m34 = |v: Vec<f64>| [[v[0], v[1], v[2], v[3]], [v[4], v[5], v[6], v[7]], [v[8], v[9], v[10], v[11]]];
    let r = row("R0_rect");
    RawCalib {
        p2: m34(row("P2")),
        r0_rect: [[r[0], r[1], r[2]], [r[3], r[4], r[5]], [r[6], r[7], r[8]]],
        tr_velo_to_cam: m34(row("Tr_velo_to_cam")),
    }
}

impl RawCalib {
    /// `x ~ P2 * R0_rect * Tr_velo_to_cam * [X; 1]`: (u, v, third homogeneous component = depth).
    fn project(&self, x: DVec3) -> (f64, f64, f64) {
        let x = [x.x, x.y, x.z];
        let tr = &self.tr_velo_to_cam;
        let cam0: [f64; 3] = std::array::from_fn(|r| (0..3).map(|c| tr[r][c] * x[c]).sum::<f64>() + tr[r][3]);
        let rect: [f64; 3] = std::array::from_fn(|r| (0..3).map(|c| self.r0_rect[r][c] * cam0[c]).sum());
        let h: [f64; 3] = std::array::from_fn(|r| (0..3).map(|c| self.p2[r][c] * rect[c]).sum::<f64>() + self.p2[r][3]);
        (h[0] / h[2], h[1] / h[2], h[2])
    }
}

/// One KITTI object label line (camera coordinates are rectified camera 0).
struct Label {
    kind: String,
    truncated: f64,
    occluded: u32,
    /// left, top, right, bottom, pixels.
    bbox_px: [f64; 4],
    /// h, w, l, metres.
    dims_m: [f64; 3],
    /// Bottom centre of the 3D box, rectified camera 0, metres.
    location_m: DVec3,
}

fn labels(path: &Path) -> Vec<Label> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            assert_eq!(f.len(), 15, "label line: {l}");
            let n = |i: usize| f[i].parse::<f64>().unwrap();
            Label {
                kind: f[0].to_string(),
                truncated: n(1),
                occluded: f[2].parse::<i32>().unwrap().max(0) as u32,
                bbox_px: [n(4), n(5), n(6), n(7)],
                dims_m: [n(8), n(9), n(10)],
                location_m: DVec3::new(n(11), n(12), n(13)),
            }
        })
        .collect()
}

/// Everything a frame's checks need.
struct Frame {
    name: &'static str,
    points_velodyne: Vec<DVec3>,
    camera: Camera,
    camera_from_velodyne: Pose,
    raw: RawCalib,
    labels: Vec<Label>,
}

fn load_frame(dir: &Path, name: &'static str) -> Frame {
    let calib_path = dir.join(format!("calib/{name}.txt"));
    let calib = KittiCalib::read(&calib_path).unwrap();
    let (chunk, skipped) = read_kitti_bin(&dir.join(format!("velodyne/{name}.bin"))).unwrap();
    assert_eq!(skipped, 0, "{name}: non-finite records");
    let image = read_image_info(&dir.join(format!("image_2/{name}.png"))).unwrap();
    let k = calib.intrinsics(2);
    let camera = Camera::pinhole(
        image.width_px,
        image.height_px,
        Intrinsics { fx: k.fx_px, fy: k.fy_px, cx: k.cx_px, cy: k.cy_px },
        BrownConrady::default(),
    );
    let a = calib.camera_i_from_velodyne(2);
    Frame {
        name,
        points_velodyne: chunk.positions_m,
        camera,
        camera_from_velodyne: Pose::from_mat3_translation(a.matrix3, a.translation),
        raw: raw_calib(&calib_path),
        labels: labels(&dir.join(format!("label_2/{name}.txt"))),
    }
}

fn project(frame: &Frame, gpu: Option<(&GpuContext, &ProjectPointsPipeline)>) -> Vec<ProjectedPoint> {
    let out = project_world_points(gpu, &frame.camera, &frame.camera_from_velodyne, &frame.points_velodyne).unwrap();
    assert_eq!(out.len(), frame.points_velodyne.len());
    assert!(out.iter().all(|p| p.code != u32::MAX), "{}: unwritten outputs", frame.name);
    out
}

fn gpu() -> (GpuContext, ProjectPointsPipeline) {
    let ctx = GpuContext::new().expect("a wgpu adapter is required for tests (install mesa-vulkan-drivers)");
    let pipeline = ProjectPointsPipeline::new(&ctx).unwrap();
    (ctx, pipeline)
}

fn frames() -> Option<Vec<Frame>> {
    let dir = shared_data("kitti_object_3frames")?;
    Some(FRAMES.iter().map(|name| load_frame(&dir, name)).collect())
}

#[test]
fn kitti_frames_project_like_the_raw_p2_r0_tr_formula_in_f64() {
    let Some(frames) = frames() else { return };
    for frame in &frames {
        let cpu = project(frame, None);
        let (mut compared, mut max_px, mut max_depth_m) = (0usize, 0.0f64, 0.0f64);
        for (p, x) in cpu.iter().zip(&frame.points_velodyne) {
            let (u, v, depth_m) = frame.raw.project(*x);
            if p.code != 0 {
                // Rejected points: behind the camera or outside the image by the reference too.
                let inside = depth_m > 0.05 && u >= -0.5 + 1e-3 && v >= -0.5 + 1e-3;
                let inside = inside && u < frame.camera.width_px as f64 - 0.5 - 1e-3;
                let inside = inside && v < frame.camera.height_px as f64 - 0.5 - 1e-3;
                assert!(!inside, "{}: code {} but the reference puts {x} at ({u}, {v})", frame.name, p.code);
                continue;
            }
            compared += 1;
            max_px = max_px.max((f64::from(p.u_px) - u).hypot(f64::from(p.v_px) - v));
            max_depth_m = max_depth_m.max((f64::from(p.depth_m) - depth_m).abs());
        }
        eprintln!("{}: {compared} points vs KITTI f64 formula: max {max_px:.2e} px, {max_depth_m:.2e} m", frame.name);
        assert!(compared > 10_000, "{}: only {compared} points inside", frame.name);
        assert!(max_px < F32_VS_KITTI_F64_TOL_PX, "{}: {max_px} px >= {F32_VS_KITTI_F64_TOL_PX}", frame.name);
        assert!(max_depth_m < DEPTH_TOL_M, "{}: {max_depth_m} m >= {DEPTH_TOL_M}", frame.name);
    }
}

#[test]
fn kitti_frames_put_lidar_points_inside_the_image_and_the_labelled_boxes() {
    let Some(frames) = frames() else { return };
    let (ctx, pipeline) = gpu();
    let mut boxes_checked = 0;
    for frame in &frames {
        for (backend, out) in [("cpu", project(frame, None)), ("gpu", project(frame, Some((&ctx, &pipeline))))] {
            let inside: Vec<&ProjectedPoint> = out.iter().filter(|p| p.code == 0).collect();
            let fraction = inside.len() as f64 / out.len() as f64;
            eprintln!("{} {backend}: {:.1} % of {} points inside", frame.name, 100.0 * fraction, out.len());
            assert!(
                (MIN_INSIDE_FRACTION..MAX_INSIDE_FRACTION).contains(&fraction),
                "{} {backend}: inside fraction {fraction} outside [{MIN_INSIDE_FRACTION}, {MAX_INSIDE_FRACTION})",
                frame.name
            );
            for label in &frame.labels {
                let usable = matches!(label.kind.as_str(), "Car" | "Pedestrian" | "Cyclist")
                    && label.truncated <= MAX_TRUNCATION
                    && label.occluded <= MAX_OCCLUSION;
                if !usable {
                    continue;
                }
                let [left, top, right, bottom] = label.bbox_px;
                let [_, w, l] = label.dims_m;
                let half_depth_m = 0.5 * w.max(l) + BOX_DEPTH_MARGIN_M;
                let area_px2 = (right - left) * (bottom - top);
                let min_hits = MIN_POINTS_PER_BOX.max((MIN_POINTS_PER_BOX_PX2 * area_px2).ceil() as usize);
                let hits = inside
                    .iter()
                    .filter(|p| {
                        let (u, v) = (f64::from(p.u_px), f64::from(p.v_px));
                        (left..=right).contains(&u)
                            && (top..=bottom).contains(&v)
                            && (f64::from(p.depth_m) - label.location_m.z).abs() <= half_depth_m
                    })
                    .count();
                let (kind, z_m) = (&label.kind, label.location_m.z);
                eprintln!(
                    "{} {backend}: {kind} at {z_m:.1} m: {hits} points in its {area_px2:.0} px^2 box",
                    frame.name
                );
                assert!(hits >= min_hits, "{} {backend}: {kind} at {z_m} m has {hits} < {min_hits} points", frame.name);
                boxes_checked += 1;
            }
        }
    }
    // 000000: pedestrian; 000001: car (the cyclist is occlusion 3); 000002: car. Both backends.
    assert_eq!(boxes_checked, 6, "usable labelled boxes");
}

#[test]
fn kitti_frames_gpu_matches_cpu_twin_except_at_image_edges() {
    let Some(frames) = frames() else { return };
    let (ctx, pipeline) = gpu();
    for frame in &frames {
        let cpu = project(frame, None);
        let gpu = project(frame, Some((&ctx, &pipeline)));
        let (w, h) = (f64::from(frame.camera.width_px), f64::from(frame.camera.height_px));
        let (mut mismatched, mut max_px) = (0usize, 0.0f64);
        for (i, (c, g)) in cpu.iter().zip(&gpu).enumerate() {
            if c.code != g.code {
                let (u, v) = (f64::from(c.u_px), f64::from(c.v_px));
                let edge_dist =
                    (u + 0.5).abs().min((u - (w - 0.5)).abs()).min((v + 0.5).abs()).min((v - (h - 0.5)).abs());
                assert!(
                    edge_dist < EDGE_TOL_PX && c.code.max(g.code) == 2 && c.code.min(g.code) == 0,
                    "{} point {i}: cpu {c:?} vs gpu {g:?} ({edge_dist} px from the border)",
                    frame.name
                );
                mismatched += 1;
                continue;
            }
            if c.code == 0 {
                max_px = max_px.max((f64::from(c.u_px - g.u_px)).hypot(f64::from(c.v_px - g.v_px)));
            }
        }
        eprintln!("{}: gpu vs cpu max {max_px:.2e} px, {mismatched} edge flips", frame.name);
        assert!(max_px < GPU_VS_CPU_TOL_PX, "{}: {max_px} px >= {GPU_VS_CPU_TOL_PX}", frame.name);
        assert!(mismatched <= 10, "{}: {mismatched} code flips", frame.name);
    }
}

/// Overlay colour of projected points (absent from KITTI street scenes).
const OVERLAY_MAGENTA: [u8; 4] = [255, 0, 255, 255];
/// Magenta pixels a usable labelled box must hold in the rendered overlay (fraction of its area).
const MIN_OVERLAY_COVERAGE: f64 = 0.02;

#[test]
fn kitti_rendered_overlay_shows_points_on_the_labelled_objects() {
    use georay_render::overlay::{draw_marker, stroke_rect, Marker, Rect};
    let Some(frames) = frames() else { return };
    let dir = shared_data("kitti_object_3frames").unwrap();
    let out_dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let mut boxes_checked = 0;
    for frame in &frames {
        let rgb = georay::io::read_image(&dir.join(format!("image_2/{}.png", frame.name))).unwrap();
        let rgba: Vec<u8> = rgb.pixels().flat_map(|p| [p[0], p[1], p[2], 255]).collect();
        let mut overlay = georay_render::RgbaImage::from_rgba(rgb.width(), rgb.height(), rgba).unwrap();
        for p in project(frame, None).iter().filter(|p| p.code == 0) {
            draw_marker(&mut overlay, glam::Vec2::new(p.u_px, p.v_px), Marker::Disc, 2.0, OVERLAY_MAGENTA);
        }
        for label in &frame.labels {
            let usable = matches!(label.kind.as_str(), "Car" | "Pedestrian" | "Cyclist")
                && label.truncated <= MAX_TRUNCATION
                && label.occluded <= MAX_OCCLUSION
                && label.location_m.z < 40.0;
            if !usable {
                continue;
            }
            let [left, top, right, bottom] = label.bbox_px.map(|v| v.round() as i64);
            let mut magenta = 0usize;
            for y in top.max(0)..=bottom.min(overlay.height as i64 - 1) {
                for x in left.max(0)..=right.min(overlay.width as i64 - 1) {
                    magenta += usize::from(overlay.pixel(x as u32, y as u32) == Some(OVERLAY_MAGENTA));
                }
            }
            let area = ((right - left + 1) * (bottom - top + 1)) as f64;
            let coverage = magenta as f64 / area;
            eprintln!(
                "{}: {} at {:.1} m: {:.1} % of its box is overlay",
                frame.name,
                label.kind,
                label.location_m.z,
                100.0 * coverage
            );
            assert!(coverage >= MIN_OVERLAY_COVERAGE, "{}: {} box only {coverage} covered", frame.name, label.kind);
            boxes_checked += 1;
        }
        for label in &frame.labels {
            let [l, t, r, b] = label.bbox_px;
            let rect = Rect::new(l as i32, t as i32, (r - l) as u32, (b - t) as u32);
            stroke_rect(&mut overlay, rect, 2, [0, 255, 0, 255]);
        }
        // Evidence for a person: target/<profile>/tmp/kitti_overlay_<frame>.png
        georay_render::write_png(&out_dir.join(format!("kitti_overlay_{}.png", frame.name)), &overlay).unwrap();
    }
    assert!(boxes_checked >= 2, "usable near labelled boxes: {boxes_checked}");
}
