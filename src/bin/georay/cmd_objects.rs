//! `georay objects`: 3D positions of 2D detections from the synchronised LiDAR, merged into an
//! object map (CSV, GeoJSON, top view and 3D view), for a project or KITTI object frames.

use std::path::{Path, PathBuf};

use anyhow::Context;
use serde_json::json;

use georay::fusion::sensors::project_trajectory;
use georay::geometry::geodesy::{Geodetic, MappingFrame};
use georay::objects::associate::AssociationOptions;
use georay::objects::detections_load::{load_detections, LoadOptions};
use georay::objects::kitti_frames::{kitti_errors, kitti_frame_ids, label_detections, observe_kitti};
use georay::objects::matching::Warnings;
use georay::objects::object_map::{merge_observations, MapObject, MergeOptions};
use georay::objects::observe::Observation;
use georay::objects::outputs::{objects_csv, write_text};
use georay::objects::project_run::{observe_project, ObserveOptions};
use georay::objects::summary::{write_map_files, write_summary, RunReport};
use georay::project::Project;
use georay::report::draw::save_png;
use georay::report::objects_views::{lidar_sample, render_3d_view, render_top_view, MAX_VIEW_POINTS};
use georay::Backend;

use crate::cmd_objects_model::{check_available, detect_project, ModelArgs};
use crate::device::Device;
use crate::exit_code::{Exit, NOTHING_PRODUCED};

/// Arguments of `georay objects`.
#[derive(clap::Args)]
pub struct Args {
    /// The project (TOML); leave out with --kitti.
    project: Option<PathBuf>,
    /// Detections: a georay detections JSON, YOLO txt files (flat, or one sub-folder per camera,
    /// with classes.txt / obj.names), or COCO results JSON; a folder or one file. With --kitti it
    /// defaults to the frames' label_2 boxes.
    #[arg(long)]
    detections: Option<PathBuf>,
    /// KITTI object frames (image_2/, velodyne/, calib/, label_2/) instead of a project; each frame
    /// is its own scene (positions in its Velodyne frame) and the labels' 3D centres are compared.
    #[arg(long, conflicts_with = "project")]
    kitti: Option<PathBuf>,
    /// Output folder: observations.csv, objects.csv, objects.geojson, top_view.png, view_3d.png,
    /// summary.json.
    #[arg(long)]
    out: PathBuf,
    /// Class names file for YOLO class ids / COCO category ids (and --model's classes).
    #[arg(long)]
    names: Option<PathBuf>,
    /// Run this ONNX detection model (YOLO-style output, [1, 4 + C, N], [1, N, 4 + C] or
    /// [1, N, 5 + C]) on the project's images instead of reading --detections; its boxes are written
    /// to OUT/detections.json. Needs --names and a georay built with `--features onnx`.
    #[arg(long, conflicts_with_all = ["detections", "kitti"])]
    model: Option<PathBuf>,
    /// --model: candidates below this score are dropped.
    #[arg(long, default_value_t = 0.25)]
    model_confidence: f32,
    /// --model: same-class boxes overlapping a better one by more than this IoU are suppressed.
    #[arg(long, default_value_t = 0.45)]
    model_iou: f32,
    /// --model: input W,H for a model whose input size is symbolic (default 640,640); images are
    /// letterboxed into it (aspect kept, grey border).
    #[arg(long, value_delimiter = ',')]
    model_input_px: Option<Vec<u32>>,
    /// COCO annotations file (image ids to file names, categories).
    #[arg(long)]
    coco_annotations: Option<PathBuf>,
    /// Width and height of the centred box region read, fraction of the box.
    #[arg(long, default_value_t = 0.5)]
    central_fraction: f64,
    /// Depth tolerance tau = max(TAU_MIN_M, TAU_RELATIVE * median depth).
    #[arg(long, default_value_t = 0.5)]
    tau_min_m: f64,
    #[arg(long, default_value_t = 0.1)]
    tau_relative: f64,
    /// Fewer points within tau than this: no LiDAR support.
    #[arg(long, default_value_t = 3)]
    min_points: usize,
    /// Report the visible-surface median only (no class-size correction along the viewing ray).
    #[arg(long)]
    no_size_correction: bool,
    /// The synchronised scan: LiDAR points within this many seconds of the image time.
    #[arg(long, default_value_t = 0.05)]
    sync_window_s: f64,
    /// Beyond the rule: a detection the synchronised scan leaves without support is placed from
    /// the points within this many seconds (the static scene seen by several scans; small objects
    /// far away); 0 = off.
    #[arg(long, default_value_t = 0.25)]
    support_window_s: f64,
    /// Skip boxes below this confidence.
    #[arg(long, default_value_t = 0.0)]
    min_confidence: f64,
    /// Objects seen fewer times are unconfirmed (kept in objects.csv, left out of the GeoJSON).
    #[arg(long, default_value_t = 2)]
    min_observations: usize,
    /// The mapping frame is local ENU about this origin (LAT,LON,H degrees, metres), for the
    /// GeoJSON, when the project's [trajectory] frame is as_stored.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    frame_origin: Option<Vec<f64>>,
    /// No top view or 3D view (they need a GPU adapter; lavapipe will do).
    #[arg(long)]
    no_views: bool,
    #[arg(long, value_enum, default_value = "auto")]
    backend: Backend,
    /// Print a JSON summary.
    #[arg(long)]
    json: bool,
}

fn options(args: &Args) -> anyhow::Result<ObserveOptions> {
    anyhow::ensure!(
        args.central_fraction > 0.0 && args.central_fraction <= 1.0,
        "--central-fraction must be in (0, 1]"
    );
    anyhow::ensure!(args.tau_min_m >= 0.0 && args.tau_relative >= 0.0, "--tau-min-m and --tau-relative must be >= 0");
    if let Some(o) = &args.frame_origin {
        anyhow::ensure!(o.len() == 3 && o.iter().all(|v| v.is_finite()), "--frame-origin takes LAT,LON,H");
    }
    anyhow::ensure!(args.sync_window_s > 0.0 && args.sync_window_s.is_finite(), "--sync-window-s must be > 0");
    anyhow::ensure!(
        args.support_window_s >= 0.0 && args.support_window_s.is_finite(),
        "--support-window-s must be >= 0 (0 = off)"
    );
    Ok(ObserveOptions {
        association: AssociationOptions {
            central_fraction: args.central_fraction,
            tau_min_m: args.tau_min_m,
            tau_relative: args.tau_relative,
            min_points: args.min_points,
            size_correction: !args.no_size_correction,
        },
        sync_half_window_s: args.sync_window_s,
        min_confidence: args.min_confidence,
        support_half_window_s: args.support_window_s,
    })
}

fn frame_of(args: &Args, project: &Project) -> Option<MappingFrame> {
    project.trajectory.frame.mapping_frame().or_else(|| {
        args.frame_origin.as_ref().map(|o| MappingFrame::LocalEnu { origin: Geodetic::from_degrees(o[0], o[1], o[2]) })
    })
}

fn write_views(
    out: &Path,
    device: &Device,
    points: &[glam::DVec3],
    objects: &[MapObject],
    stem: &str,
) -> anyhow::Result<Vec<PathBuf>> {
    let ctx = device
        .get()
        .context("the top view and 3D view need a GPU adapter (lavapipe will do); --no-views leaves them out")?;
    let confirmed = objects.iter().filter(|o| o.confirmed).count();
    let title = format!(
        "{confirmed} objects ({} unconfirmed, grey) over {} LiDAR points",
        objects.len() - confirmed,
        points.len()
    );
    let (top, view3d) = (out.join(format!("{stem}top_view.png")), out.join(format!("{stem}view_3d.png")));
    save_png(&top, &render_top_view(ctx, points, objects, &format!("top view: {title}"))?)?;
    save_png(&view3d, &render_3d_view(ctx, points, objects, &format!("3D view: {title}"))?)?;
    Ok(vec![top, view3d])
}

pub fn run(args: Args, device: &Device) -> anyhow::Result<()> {
    if let Some(model) = &args.model {
        check_available(model)?;
    }
    georay::io::check_output_dir(&args.out)?;
    std::fs::create_dir_all(&args.out).with_context(|| format!("creating {}", args.out.display()))?;
    let opts = options(&args)?;
    let backend = device.resolve(args.backend)?;
    let load = LoadOptions { names: args.names.clone(), coco_annotations: args.coco_annotations.clone() };
    let merge = MergeOptions { min_observations: args.min_observations, ..MergeOptions::default() };
    let mut files = Vec::new();
    let mut extra = json!({});
    let (observations, warnings, objects): (Vec<Observation>, Warnings, Vec<MapObject>);
    if let Some(dir) = &args.kitti {
        let loaded = match &args.detections {
            Some(d) => load_detections(d, &load)?,
            None => label_detections(dir, &kitti_frame_ids(dir)?)?,
        };
        let (obs, w) = observe_kitti(dir, &loaded, backend, &opts.association, opts.min_confidence)?;
        // Frames are separate scenes: no merging across them, every observation its own object.
        objects = merge_observations(&obs, &MergeOptions { min_observations: 1, ..merge }).into_iter().collect();
        if args.detections.is_none() {
            extra = json!({"kitti_errors_vs_labels": kitti_errors(dir, &obs)?});
        }
        files.push(write_text(&args.out, "objects.csv", &objects_csv(&objects, None)?)?);
        if !args.no_views {
            for id in kitti_frame_ids(dir)? {
                let (chunk, _) = georay::io::read_kitti_bin(&dir.join("velodyne").join(format!("{id}.bin")))?;
                let frame_objects: Vec<MapObject> =
                    objects.iter().filter(|o| obs[o.members[0]].frame == id).cloned().collect();
                files.extend(write_views(&args.out, device, &chunk.positions_m, &frame_objects, &format!("{id}_"))?);
            }
        }
        (observations, warnings) = (obs, w);
    } else {
        let project_path = args.project.as_ref().context("give PROJECT.toml (or --kitti DIR)")?;
        let project = Project::load(project_path)?;
        let trajectory = project_trajectory(&project)?;
        let loaded = match &args.model {
            Some(model) => {
                let model_args = ModelArgs {
                    model,
                    names: args.names.as_deref(),
                    confidence: args.model_confidence,
                    iou: args.model_iou,
                    input_px: args.model_input_px.as_deref(),
                };
                let (file, images) = detect_project(&project, &trajectory, &model_args, &args.out, !args.json)?;
                extra = json!({"model": model, "model_images": images});
                files.push(file.clone());
                load_detections(&file, &LoadOptions::default())?
            }
            None => {
                let detections = args
                    .detections
                    .as_ref()
                    .context("--detections DIR (or --model MODEL.onnx) is required with a project")?;
                load_detections(detections, &load)?
            }
        };
        let run = observe_project(&project, &trajectory, &loaded, backend, &opts)?;
        objects = merge_observations(&run.observations, &merge);
        let (map_files, map_extra) = write_map_files(&args.out, &objects, frame_of(&args, &project))?;
        files.extend(map_files);
        extra["sync"] = json!(run.sync);
        if let (Some(e), Some(m)) = (extra.as_object_mut(), map_extra.as_object()) {
            e.extend(m.clone());
        }
        if !args.no_views {
            let paths: Vec<PathBuf> = project.lidars.iter().flat_map(|l| l.paths.clone()).collect();
            let points = lidar_sample(&paths, MAX_VIEW_POINTS)?;
            files.extend(write_views(&args.out, device, &points, &objects, "")?);
        }
        (observations, warnings) = (run.observations, run.warnings);
    }
    let report = RunReport {
        observations: &observations,
        objects: &objects,
        warnings: &warnings,
        backend: format!("{:?}", backend.compute()),
        options: &opts,
    };
    let summary = write_summary(&args.out, &report, files, &extra)?;
    let text = serde_json::to_string_pretty(&summary)?;
    let supported = observations.iter().filter(|o| o.raw.is_some()).count();
    if warnings.total() > 0 {
        tracing::warn!("{} input problems counted (see summary.json warnings)", warnings.total());
    }
    if args.json {
        crate::emit(&text)?;
    } else {
        crate::emit(&format!(
            "{} detections, {supported} with LiDAR support; {} objects ({} confirmed); {} warnings; wrote {}",
            observations.len(),
            objects.len(),
            objects.iter().filter(|o| o.confirmed).count(),
            warnings.total(),
            args.out.display()
        ))?;
    }
    if supported == 0 {
        return Err(anyhow::Error::new(Exit {
            code: NOTHING_PRODUCED,
            message: "no detection has LiDAR support".into(),
        }));
    }
    Ok(())
}
