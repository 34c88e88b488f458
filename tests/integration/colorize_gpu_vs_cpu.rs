//! Colorize on the GPU backend (project_points -> splat_depth -> visibility_sample kernels) against
//! the CPU backend (their twins) on a small simulated corridor with a camera mask: the same images
//! chosen and the same view counts for every point, RGB within the projections' f32 rounding; with
//! the default (sloped splats, medoid of the nearest views) the same within a documented share.

use georay::fusion::colorize::{colorize_file, ColorizeOptions, ColorizeSummary, IMAGE_ID_FIELD, VIEW_COUNT_FIELD};
use georay::fusion::colorize_blend::ColorPolicy;
use georay::gpu::{GpuContext, ResolvedBackend};
use georay::io::{read_point_cloud, ExtraValues, PointChunk};
use georay::project::Project;
use georay::sim::{generate, SimConfig};

/// GPU and CPU `project_points` agree within this (project_points_backends' bound), pixels.
const PROJECTION_TOL_PX: f64 = 5e-3;
/// Largest RGB difference, 16-bit LAS units: visibility_sample's GPU and twin colours agree within
/// 1e-3 of an 8-bit step for the same projection, but the projections themselves may differ by
/// PROJECTION_TOL_PX and a bilinear sample moves by at most 255 per pixel: 255 * 5e-3 * 257 u16.
const RGB_TOL_U16: i32 = (255.0 * PROJECTION_TOL_PX * 257.0 + 1.0) as i32;
/// Fraction of colour channels that may differ by more than 1 u16 unit (u16 rounding of the same
/// colour differs by at most 1; larger steps need a projection difference on a sharp edge).
const RGB_BEYOND_ROUNDING_MAX_FRACTION: f64 = 1e-3;
/// Medoid policy: points whose medoid image differs between backends (two views whose colour costs
/// tie within the f32 rounding of the samples), at most this share of the coloured points.
const MEDOID_ID_MISMATCH_MAX_FRACTION: f64 = 1e-3;

fn ids_and_views(c: &PointChunk) -> (Vec<u32>, Vec<u16>) {
    let ids = match &c.extra_field(IMAGE_ID_FIELD).expect("image_id field").values {
        ExtraValues::U32(v) => v.clone(),
        other => panic!("{other:?}"),
    };
    let views = match &c.extra_field(VIEW_COUNT_FIELD).expect("view_count field").values {
        ExtraValues::U16(v) => v.clone(),
        other => panic!("{other:?}"),
    };
    (ids, views)
}

/// The first camera's mask: every fourth column band of 16 px unusable.
fn mask_first_camera(root: &std::path::Path) {
    let project_path = root.join("project.toml");
    let mut project = Project::load(&project_path).unwrap();
    let [w, h] = SimConfig::default().image_size_px;
    let mask = image::GrayImage::from_fn(w, h, |x, _| image::Luma([if (x / 16) % 4 == 3 { 0 } else { 255 }]));
    let path = root.join("mask_cam0.png");
    mask.save(&path).unwrap();
    project.cameras[0].mask = Some(path);
    project.save(&project_path).unwrap();
}

fn run(
    root: &std::path::Path,
    backend: ResolvedBackend,
    policy: ColorPolicy,
    name: &str,
) -> (ColorizeSummary, PointChunk) {
    let project = Project::load(&root.join("project.toml")).unwrap();
    let options =
        ColorizeOptions { policy, chunk_points: 150_000, normalize_exposure: true, ..ColorizeOptions::default() };
    let out = root.join(name);
    let summary =
        colorize_file(&project, &root.join("lidar/vlp16.laz"), &out, &options, backend, &mut |_, _| {}).unwrap();
    (summary, read_point_cloud(&out).unwrap())
}

#[test]
fn colorize_gpu_backend_matches_cpu_backend_on_corridor() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = SimConfig { length_m: 40.0, kitti_sequence: false, ..SimConfig::default() };
    generate(&cfg, dir.path(), &mut |_| {}).unwrap();
    mask_first_camera(dir.path());
    let ctx = GpuContext::new().expect("tests need a wgpu adapter (lavapipe in CI)");
    for policy in [ColorPolicy::Weighted, ColorPolicy::Medoid] {
        compare_backends(dir.path(), &ctx, policy);
    }
}

fn compare_backends(root: &std::path::Path, ctx: &GpuContext, policy: ColorPolicy) {
    let (cpu_summary, on_cpu) = run(root, ResolvedBackend::cpu(), policy, "cpu.laz");
    let (gpu_summary, on_gpu) = run(root, ResolvedBackend::gpu(ctx), policy, "gpu.laz");
    assert_eq!((cpu_summary.backend.as_str(), gpu_summary.backend.as_str()), ("cpu", "gpu"));
    assert_eq!(on_cpu.len(), on_gpu.len());
    let (cpu_ids, cpu_views) = ids_and_views(&on_cpu);
    let (gpu_ids, gpu_views) = ids_and_views(&on_gpu);
    let id_mismatches = cpu_ids.iter().zip(&gpu_ids).filter(|(a, b)| a != b).count();
    let view_mismatches = cpu_views.iter().zip(&gpu_views).filter(|(a, b)| a != b).count();
    let (cpu_rgb, gpu_rgb) = (on_cpu.rgb_u16.as_ref().unwrap(), on_gpu.rgb_u16.as_ref().unwrap());
    // Colours compared where both backends chose the same image.
    let diffs: Vec<i32> = (0..cpu_rgb.len())
        .filter(|&i| cpu_ids[i] == gpu_ids[i])
        .flat_map(|i| (0..3).map(move |k| (i32::from(cpu_rgb[i][k]) - i32::from(gpu_rgb[i][k])).abs()))
        .collect();
    let max_rgb_diff = diffs.iter().copied().max().unwrap_or(0);
    let beyond_rounding = diffs.iter().filter(|&&d| d > 1).count() as f64 / diffs.len().max(1) as f64;
    eprintln!(
        "{policy:?}: {} points, {} coloured: image_id mismatches {id_mismatches}, view_count mismatches {view_mismatches}, \
         max RGB diff {max_rgb_diff} u16, channels > 1 u16 apart {beyond_rounding:.2e}; cpu {:.2} s, gpu {:.2} s",
        on_cpu.len(),
        cpu_summary.points_colored,
        cpu_summary.elapsed_s,
        gpu_summary.elapsed_s
    );
    assert!(cpu_summary.points_colored > on_cpu.len() as u64 / 2, "corridor mostly uncoloured");
    let id_mismatch_share = id_mismatches as f64 / cpu_summary.points_colored.max(1) as f64;
    match policy {
        ColorPolicy::Medoid => assert!(
            id_mismatch_share <= MEDOID_ID_MISMATCH_MAX_FRACTION,
            "medoid image differs on {id_mismatch_share} of the coloured points (> {MEDOID_ID_MISMATCH_MAX_FRACTION})"
        ),
        _ => assert_eq!(id_mismatches, 0, "{policy:?}: image_id differs between backends"),
    }
    assert_eq!(view_mismatches, 0, "view_count differs between backends");
    assert!(max_rgb_diff <= RGB_TOL_U16, "RGB differs by {max_rgb_diff} > {RGB_TOL_U16} (u16 units)");
    assert!(
        beyond_rounding <= RGB_BEYOND_ROUNDING_MAX_FRACTION,
        "{beyond_rounding} of channels differ by more than 1 u16 (> {RGB_BEYOND_ROUNDING_MAX_FRACTION})"
    );
    assert_eq!(cpu_summary.visibility_tests, gpu_summary.visibility_tests);
    assert_eq!(cpu_summary.points_colored, gpu_summary.points_colored);
}
