//! The demo's steps after simulation: each runs one capability on the simulated corridor and
//! returns a small JSON-able record of what it did and where it wrote.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use georay::fusion::projection::project_world_points;
use georay::fusion::qc::{sim_calibration_qc, QcOptions};
use georay::fusion::sensors::{camera_from_spec, image_camera_from_world, project_trajectory};
use georay::gpu::{GpuContext, ResolvedBackend};
use georay::io::{read_kitti_bin, read_positions_near_time};
use georay::kernels::project_points::ProjectPointsPipeline;
use georay::project::Project;
use georay::registration::{register, MultiScaleConfig};
use georay::report::depth_overlay::draw_depth_dots;
use georay::report::draw::{load_image, save_png};
use georay::sim::registration_truth::{kitti_scan_pair, score_registration};
use serde::Serialize;

use crate::device::Device;

/// Seconds of LiDAR data either side of the image time drawn in the overlay (the whole drive
/// would bury the picture under points the camera cannot see).
const OVERLAY_WINDOW_S: f64 = 1.0;

/// Scans of the KITTI-format sequence registered by the ICP step (10 Hz: 0.1 s apart).
const ICP_SCANS: (usize, usize) = (40, 41);
/// The simulated LiDAR whose KITTI-format sequence the ICP step reads.
const ICP_LIDAR: &str = "vlp16";

#[derive(Serialize)]
pub struct OverlayStep {
    pub png: PathBuf,
    pub image: String,
    pub points_drawn: usize,
    pub projection_s: f64,
}

/// Project the first LiDAR's points near the image time into the middle image of the first
/// camera; draw them coloured by depth.
pub fn overlay(project_path: &Path, out: &Path, gpu: Option<&GpuContext>) -> anyhow::Result<OverlayStep> {
    let project = Project::load(project_path)?;
    let trajectory = project_trajectory(&project)?;
    let cam_spec = project.cameras.first().context("project has no camera")?;
    let camera = camera_from_spec(&cam_spec.name, &cam_spec.model)?;
    let times = cam_spec.read_image_times()?;
    let image_time = times.get(times.len() / 2).context("camera has no images")?;
    let camera_from_world = image_camera_from_world(&trajectory, cam_spec, image_time.time_s)?;
    let lidar = project.lidars.first().context("project has no LiDAR")?;
    let points = read_positions_near_time(&lidar.paths, image_time.time_s, OVERLAY_WINDOW_S)?;
    let t0 = Instant::now();
    let pipeline = gpu.map(ProjectPointsPipeline::new).transpose()?;
    let projected = project_world_points(gpu.zip(pipeline.as_ref()), &camera, &camera_from_world, &points)?;
    let projection_s = t0.elapsed().as_secs_f64();
    let image_path = cam_spec.images.join(&image_time.image);
    let mut img = load_image(&image_path, 1.0)?;
    let points_drawn = draw_depth_dots(&mut img, &projected, 2.0, 50.0, 2);
    let png = out.join(format!("overlay_{}_{}", cam_spec.name, image_time.image));
    save_png(&png, &img)?;
    Ok(OverlayStep { png, image: format!("{}/{}", cam_spec.name, image_time.image), points_drawn, projection_s })
}

#[derive(Serialize)]
pub struct IcpStep {
    pub source_scan: PathBuf,
    pub target_scan: PathBuf,
    pub error_m: f64,
    pub error_deg: f64,
    pub true_step_m: f64,
    pub fitness: f64,
    pub converged: bool,
    pub registration_s: f64,
}

/// Register two consecutive scans of the simulated KITTI sequence (sensor frame, motion
/// distorted as real scans are) and compare with the true relative pose of their start times.
pub fn icp(dataset: &Path, backend: ResolvedBackend) -> anyhow::Result<IcpStep> {
    let (t, s) = ICP_SCANS;
    let pair = kitti_scan_pair(dataset, ICP_LIDAR, t, s)?;
    let (target, _) = read_kitti_bin(&pair.target_scan)?;
    let (source, _) = read_kitti_bin(&pair.source_scan)?;
    let t0 = Instant::now();
    let result = register(
        &source.positions_m,
        &target.positions_m,
        georay::geometry::Pose::IDENTITY,
        &MultiScaleConfig::default(),
        backend,
    )?
    .result;
    let registration_s = t0.elapsed().as_secs_f64();
    let score = score_registration(&pair.true_target_from_source, &result.target_from_source);
    Ok(IcpStep {
        source_scan: pair.source_scan,
        target_scan: pair.target_scan,
        error_m: score.error_m,
        error_deg: score.error_deg,
        true_step_m: score.true_step_m,
        fitness: result.fitness,
        converged: result.converged,
        registration_s,
    })
}

#[derive(Serialize)]
pub struct QcStep {
    pub report: PathBuf,
    pub observations: usize,
    pub mean_error_px: f64,
    pub max_error_px: f64,
}

/// Calibration QC of the delivered project against the simulator's truth (lane-marking corners).
pub fn qc(project_path: &Path, out: &Path) -> anyhow::Result<QcStep> {
    let report = sim_calibration_qc(project_path, &QcOptions::default())?;
    let path = out.join("qc_report.json");
    report.write_json(&path)?;
    Ok(QcStep {
        report: path,
        observations: report.observations,
        mean_error_px: report.mean_error_px,
        max_error_px: report.max_error_px,
    })
}

#[derive(Serialize)]
pub struct ColorizeStep {
    pub output: PathBuf,
    pub summary: georay::fusion::colorize::ColorizeSummary,
    /// A picture of the coloured cloud (drawn on any wgpu adapter, lavapipe included).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub view: Option<georay::report::color_view::ColoredView>,
    /// Why there is no picture (no wgpu adapter at all).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub view_skipped: Option<String>,
}

/// Colour the corridor's LiDAR from its images, with the depth-map occlusion test.
pub fn colorize(
    project_path: &Path,
    out: &Path,
    backend: ResolvedBackend,
    device: &Device,
) -> anyhow::Result<ColorizeStep> {
    use georay::fusion::colorize::{colorize_file, ColorizeOptions};
    let project = Project::load(project_path)?;
    let input = project.lidars.first().and_then(|l| l.paths.first()).cloned().context("project has no LiDAR file")?;
    let output = out.join("vlp16_coloured.laz");
    let summary = colorize_file(&project, &input, &output, &ColorizeOptions::default(), backend, &mut |_, _| {})?;
    // The renderer needs a device even where colorize itself ran on the CPU twin: the process's
    // one (opened now when compute did not need it, as under --backend cpu).
    let (view, view_skipped) = match backend.device().map_or_else(|| device.get(), Ok) {
        Ok(ctx) => {
            let png = out.join("coloured_corridor.png");
            (Some(georay::report::color_view::render_colored_view(ctx, &output, &png, [1600, 900], 2)?), None)
        }
        Err(e) => (None, Some(e.to_string())),
    };
    Ok(ColorizeStep { output, summary, view, view_skipped })
}

#[derive(Serialize)]
pub struct ReportStep {
    pub index_html: PathBuf,
    pub report_json: PathBuf,
    pub figures: usize,
    /// QC verdict of the simulator's check points (`pass` / `fail`).
    pub qc_verdict: String,
}

/// The QC report folder of the corridor (check_points.json beside the project, the colorized cloud).
pub fn report(project_path: &Path, colored: &Path, out: &Path, device: &Device) -> anyhow::Result<ReportStep> {
    use georay::report::html_report::{write_report, ReportInputs, ReportOptions};
    let inputs = ReportInputs {
        projects: vec![project_path.to_path_buf()],
        colorized: Some(colored.to_path_buf()),
        ..ReportInputs::default()
    };
    let ctx = device.get().map_err(|e| e.to_string());
    let (report, files) = write_report(ctx, &inputs, &ReportOptions::default(), &out.join("report"), &mut |_| {})?;
    let qc_verdict = match report.qc_passed() {
        Some(true) => "pass",
        Some(false) => "fail",
        None => "none",
    };
    Ok(ReportStep {
        index_html: files.index_html,
        report_json: files.report_json,
        figures: files.figures,
        qc_verdict: qc_verdict.into(),
    })
}
