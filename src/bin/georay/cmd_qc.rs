//! `georay qc PROJECT.toml`: calibration QC of the delivered project against a truth (the
//! simulator's ground_truth/ beside the project, or --truth-dir): report.json and one PNG per
//! camera (check points true vs backprojected on the camera's busiest image, per-image bar chart).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::Context;
use glam::{DVec2, Vec2};

use georay::fusion::backproject::{backproject_in, BackprojectOptions};
use georay::fusion::image_catalog::ImageCatalog;
use georay::fusion::qc::{
    calibration_qc, lane_dash_corners, read_check_points, read_true_calibration, sim_calibration_qc,
    with_camera_mountings, CheckPoint, QcOptions,
};
use georay::fusion::sensors::project_trajectory;
use georay::project::Project;
use georay::report::snapshots::{
    draw_label, font, load_image, overlay_px, save_png, snapshot_name, GREEN, MAGENTA, TEXT_PX, WHITE, YELLOW,
};
use georay::trajectory::{read_trajectory, ReadOptions, TrajectoryFormat};
use georay_render::overlay::{draw_line, draw_marker, fill_rect, stroke_rect, Font, Marker, Rect};
use georay_render::RgbaImage;

/// Width the camera's image is scaled to in the PNG, pixels (clamped to 1/4..3 times).
const PANEL_WIDTH_PX: f64 = 960.0;
/// Height of the bar chart under the image, pixels.
const CHART_HEIGHT_PX: u32 = 200;
/// Error vectors are drawn magnified so that the largest is about this long, pixels.
const VECTOR_TARGET_PX: f64 = 40.0;

/// Arguments of `georay qc`.
#[derive(clap::Args)]
pub struct Args {
    /// Project file (TOML) with the delivered calibration and trajectory.
    project: PathBuf,
    /// Check points: JSON array of {"name", "point_in_world": [x, y, z]}; default: the lane-dash
    /// corners of the truth folder's lanes.json.
    #[arg(long)]
    check_points: Option<PathBuf>,
    /// Folder with calibration_true.json (and optionally trajectory_true.tum, lanes.json);
    /// default: ground_truth/ beside the project.
    #[arg(long)]
    truth_dir: Option<PathBuf>,
    /// Output folder for report.json and the PNGs.
    #[arg(long, default_value = "qc")]
    out: PathBuf,
    /// Only images within this distance of a check point are compared, metres.
    #[arg(long, default_value_t = 60.0)]
    max_range_m: f64,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// One check point seen by a delivered image and by the true one.
struct Pair {
    image_index: usize,
    true_px: DVec2,
    backprojected_px: DVec2,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let project = Project::load(&args.project)?;
    let beside = args.project.parent().unwrap_or(Path::new(".")).join("ground_truth");
    let truth_dir = args.truth_dir.clone().unwrap_or(beside);
    let calibration = truth_dir.join("calibration_true.json");
    anyhow::ensure!(
        calibration.is_file(),
        "no {}: give --truth-dir DIR with calibration_true.json (a simulator dataset has ground_truth/ beside \
         the project)",
        calibration.display()
    );
    let check_points: Vec<CheckPoint> = match &args.check_points {
        Some(path) => read_check_points(path)?,
        None => lane_dash_corners(&truth_dir.join("lanes.json")).context("no --check-points and no lanes.json")?,
    };
    let options = QcOptions { max_range_m: args.max_range_m };
    let delivered_trajectory = project_trajectory(&project)?;
    let true_tum = truth_dir.join("trajectory_true.tum");
    let true_trajectory = if true_tum.is_file() {
        read_trajectory(&true_tum, TrajectoryFormat::Tum, &ReadOptions::default())?
    } else {
        delivered_trajectory.clone()
    };
    let true_project = with_camera_mountings(&project, &read_true_calibration(&calibration)?)?;
    let delivered = ImageCatalog::from_project(&project, &delivered_trajectory)?;
    let truth = ImageCatalog::from_project(&true_project, &true_trajectory)?;
    let simulator = args.truth_dir.is_none() && args.check_points.is_none();
    let report = if simulator {
        sim_calibration_qc(&args.project, &options)?
    } else {
        calibration_qc(&delivered, &truth, &check_points, &options)?
    };
    std::fs::create_dir_all(&args.out).with_context(|| format!("cannot create {}", args.out.display()))?;
    let report_path = args.out.join("report.json");
    report.write_json(&report_path)?;

    let pairs = pairs(&delivered, &truth, &check_points, &options)?;
    let font = font()?;
    let mut pngs = Vec::new();
    for (ci, camera) in delivered.cameras.iter().enumerate() {
        let mine: Vec<&Pair> = pairs.iter().filter(|p| delivered.images[p.image_index].camera_index == ci).collect();
        if mine.is_empty() {
            continue;
        }
        let png = args.out.join(format!("qc_{}", snapshot_name(&camera.name, "chart")).replace("_chart.png", ".png"));
        let picture = camera_panel(&delivered, ci, &mine, &font)?;
        save_png(&png, &picture)?;
        pngs.push(png);
    }
    if args.json {
        let out = serde_json::json!({ "report": report, "report_json": report_path, "pngs": pngs });
        return crate::emit(&serde_json::to_string_pretty(&out)?);
    }
    crate::emit(&format!(
        "QC: {} of {} check points seen, {} (point, image) pairs, mean {:.3} px, max {:.3} px",
        report.check_points_seen, report.check_points, report.observations, report.mean_error_px, report.max_error_px
    ))?;
    for c in &report.cameras {
        crate::emit(&format!(
            "  {}: {} pairs in {} images, mean {:.3} px, max {:.3} px",
            c.camera, c.observations, c.images, c.mean_error_px, c.max_error_px
        ))?;
    }
    crate::emit(&format!("report: {}", report_path.display()))?;
    for png in &pngs {
        crate::emit(&format!("chart: {}", png.display()))?;
    }
    Ok(())
}

/// Every (check point, image) pair the delivered and true catalogues both see.
fn pairs(
    delivered: &ImageCatalog,
    truth: &ImageCatalog,
    check_points: &[CheckPoint],
    options: &QcOptions,
) -> anyhow::Result<Vec<Pair>> {
    let bp = BackprojectOptions { max_range_m: options.max_range_m, ..Default::default() };
    let mut out = Vec::new();
    for check in check_points {
        for hit in backproject_in(delivered, check.point_in_world, &bp)?.hits {
            let image = truth.images.get(hit.image_index).context("catalogues differ")?;
            let mut camera = truth.cameras[image.camera_index].camera;
            camera.max_range_m = options.max_range_m;
            if let Ok(seen) = camera.project(image.camera_from_world.transform_point(check.point_in_world)) {
                out.push(Pair { image_index: hit.image_index, true_px: seen.pixel, backprojected_px: hit.pixel });
            }
        }
    }
    Ok(out)
}

/// A magnification from 1, 2, 5 x 10^k that makes the largest error about VECTOR_TARGET_PX long.
fn magnification(max_error_px: f64) -> f64 {
    if max_error_px <= 0.0 || !max_error_px.is_finite() {
        return 1.0;
    }
    let want = (VECTOR_TARGET_PX / max_error_px).max(1.0);
    let decade = 10f64.powf(want.log10().floor());
    [1.0, 2.0, 5.0, 10.0].into_iter().map(|m| m * decade).rfind(|m| *m <= want).unwrap_or(1.0)
}

/// The camera's PNG: title, its image with the most pairs (true pixel green, backprojected
/// magenta, magnified error vector yellow, a key), and a bar chart of the mean error per image.
fn camera_panel(catalog: &ImageCatalog, ci: usize, pairs: &[&Pair], font: &Font) -> anyhow::Result<RgbaImage> {
    let mut per_image: BTreeMap<usize, (usize, f64, f64)> = BTreeMap::new();
    for p in pairs {
        let e = per_image.entry(p.image_index).or_default();
        let error_px = p.true_px.distance(p.backprojected_px);
        *e = (e.0 + 1, e.1 + error_px, e.2.max(error_px));
    }
    // The image with the largest summed disagreement (ties: the first) shows the error best.
    let busiest = per_image.iter().rev().max_by(|a, b| a.1 .1.total_cmp(&b.1 .1)).map(|(i, _)| *i).unwrap_or(0);
    let camera = &catalog.cameras[ci];
    let file = &catalog.images[busiest].image;
    let width_px = f64::from(camera.camera.width_px.max(1));
    let scale = (PANEL_WIDTH_PX / width_px).clamp(0.25, 3.0);
    let photo = load_image(&camera.images_dir.join(file), scale)?;
    let title_h = 2 * TEXT_PX as u32 + 16;
    let canvas_w = photo.width.max(640);
    let mut canvas = RgbaImage::new(canvas_w, title_h + photo.height + CHART_HEIGHT_PX, [24, 24, 28, 255]);
    let x0 = (canvas_w - photo.width) / 2;
    for y in 0..photo.height {
        for x in 0..photo.width {
            if let Some(p) = photo.pixel(x, y) {
                canvas.set_pixel(x0 + x, title_h + y, p);
            }
        }
    }
    let (count, sum, max) = per_image.values().fold((0, 0.0, 0.0f64), |a, v| (a.0 + v.0, a.1 + v.1, a.2.max(v.2)));
    let title = format!(
        "camera {}: {count} check-point observations in {} images, mean {:.3} px, max {:.3} px",
        camera.name,
        per_image.len(),
        sum / count.max(1) as f64,
        max
    );
    draw_label(&mut canvas, font, &title, Vec2::new(6.0, 6.0), WHITE);
    let mine: Vec<_> = pairs.iter().filter(|p| p.image_index == busiest).collect();
    let worst = mine.iter().map(|p| p.true_px.distance(p.backprojected_px)).fold(0.0, f64::max);
    let k = magnification(worst * scale);
    let subtitle = format!("image {file} ({} points, worst {worst:.2} px); error vectors x{k}", mine.len());
    draw_label(&mut canvas, font, &subtitle, Vec2::new(6.0, TEXT_PX + 12.0), WHITE);
    let at = |px: DVec2| overlay_px(px * scale) + Vec2::new(x0 as f32, title_h as f32);
    for p in &mine {
        let (t, b) = (at(p.true_px), at(p.backprojected_px));
        draw_marker(&mut canvas, b, Marker::Circle, 12.0, MAGENTA);
        draw_marker(&mut canvas, t, Marker::Cross, 12.0, GREEN);
        draw_line(&mut canvas, t, t + (b - t) * k as f32, 2.0, YELLOW);
    }
    let key_x = x0 as f32 + 6.0;
    let key_y = (title_h + photo.height) as f32 - 3.0 * (TEXT_PX + 6.0) - 4.0;
    draw_label(&mut canvas, font, "+ true pixel (true calibration)", Vec2::new(key_x, key_y), GREEN);
    let bp_key = "o backprojected (delivered calibration)";
    draw_label(&mut canvas, font, bp_key, Vec2::new(key_x, key_y + TEXT_PX + 6.0), MAGENTA);
    let vec_key = format!("- error vector, magnified x{k}");
    draw_label(&mut canvas, font, &vec_key, Vec2::new(key_x, key_y + 2.0 * (TEXT_PX + 6.0)), YELLOW);
    bar_chart(&mut canvas, font, catalog, &per_image, title_h + photo.height, busiest);
    Ok(canvas)
}

/// Mean error per image (bars, in catalogue order; the pictured image highlighted) under `top`.
fn bar_chart(
    canvas: &mut RgbaImage,
    font: &Font,
    catalog: &ImageCatalog,
    per_image: &BTreeMap<usize, (usize, f64, f64)>,
    top: u32,
    highlighted: usize,
) {
    let (left, right, top_px, bottom) =
        (70i32, canvas.width as i32 - 20, top as i32 + 34, (top + CHART_HEIGHT_PX) as i32 - 30);
    let plot_h = (bottom - top_px).max(1);
    let y_max = per_image.values().map(|v| v.1 / v.0.max(1) as f64).fold(0.0, f64::max).max(1e-3) * 1.1;
    let heading = "mean reprojection disagreement per image, px";
    draw_label(canvas, font, heading, Vec2::new(left as f32, top as f32 + 8.0), WHITE);
    stroke_rect(canvas, Rect::new(left, top_px, (right - left) as u32, plot_h as u32), 1, [160, 160, 160, 255]);
    let n = per_image.len().max(1) as i32;
    let slot = ((right - left) / n).max(1);
    for (j, (&index, v)) in per_image.iter().enumerate() {
        let mean = v.1 / v.0.max(1) as f64;
        let h = ((mean / y_max) * f64::from(plot_h)).round().max(1.0) as i32;
        let x = left + j as i32 * slot + slot / 6;
        let color = if index == highlighted { MAGENTA } else { [90, 170, 255, 255] };
        fill_rect(canvas, Rect::new(x, bottom - h, (slot * 2 / 3).max(1) as u32, h as u32), color);
        if slot >= 40 {
            let value = format!("{mean:.3}");
            draw_label(canvas, font, &value, Vec2::new(x as f32 + 2.0, (bottom - h) as f32 - TEXT_PX - 4.0), WHITE);
        }
    }
    let ymax_label = format!("{y_max:.3}");
    draw_label(canvas, font, &ymax_label, Vec2::new(4.0, top_px as f32), WHITE);
    draw_label(canvas, font, "0", Vec2::new(40.0, bottom as f32 - TEXT_PX), WHITE);
    let name =
        |i: Option<(&usize, &(usize, f64, f64))>| i.map_or(String::new(), |(i, _)| catalog.images[*i].image.clone());
    draw_label(canvas, font, &name(per_image.iter().next()), Vec2::new(left as f32, bottom as f32 + 6.0), WHITE);
    let last = name(per_image.iter().next_back());
    let (w, _) = font.measure(&last, TEXT_PX);
    draw_label(canvas, font, &last, Vec2::new(right as f32 - w, bottom as f32 + 6.0), WHITE);
}
