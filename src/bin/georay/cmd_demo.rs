//! `georay demo`: simulate a small corridor, then run every capability on it and index the results.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use georay::fusion::projection::project_world_points;
use georay::fusion::sensors::{camera_from_spec, image_camera_from_world, project_trajectory};
use georay::gpu::GpuContext;
use georay::io::{open_point_cloud, write_atomically};
use georay::kernels::project_points::ProjectPointsPipeline;
use georay::project::Project;
use georay::sim::{generate, SimConfig};
use georay::Backend;
use serde::Serialize;

/// Arguments of `georay demo`.
#[derive(clap::Args)]
pub struct Args {
    /// Output folder.
    #[arg(long, default_value = "demo_out")]
    out: PathBuf,
    /// Compute backend for the kernels.
    #[arg(long, value_enum, default_value = "auto")]
    backend: Backend,
    /// Print the index as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct DemoIndex {
    dataset: PathBuf,
    project: PathBuf,
    backend: String,
    simulation_s: f64,
    lidar_points: u64,
    images: u64,
    overlay_png: PathBuf,
    overlay_image: String,
    points_projected_into_overlay: usize,
    projection_s: f64,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let bar = crate::progress::spinner(!args.json);
    let dataset = args.out.join("dataset");
    let t0 = Instant::now();
    let summary = generate(&SimConfig::default(), &dataset, &mut |m| bar.set_message(format!("simulating: {m}")))?;
    let simulation_s = t0.elapsed().as_secs_f64();
    bar.set_message("projecting LiDAR points into an image");
    let gpu = GpuContext::resolve(args.backend)?;
    let backend = gpu.as_ref().map_or("cpu".to_string(), |g| format!("gpu ({})", g.adapter.name));
    let (overlay_png, overlay_image, drawn, projection_s) = overlay(&summary.project, &args.out, gpu.as_ref())?;
    bar.finish_and_clear();
    let index = DemoIndex {
        dataset,
        project: summary.project.clone(),
        backend,
        simulation_s,
        lidar_points: summary.lidar_points,
        images: summary.images,
        overlay_png,
        overlay_image,
        points_projected_into_overlay: drawn,
        projection_s,
    };
    let index_path = args.out.join("index.json");
    let text = serde_json::to_string_pretty(&index)?;
    write_atomically(&index_path, |f| {
        std::io::Write::write_all(f, text.as_bytes()).map_err(|e| georay::Error::io(&index_path, e))
    })?;
    if args.json {
        println!("{text}");
    } else {
        println!(
            "georay demo: {} LiDAR points, {} images simulated in {:.1} s",
            index.lidar_points, index.images, simulation_s
        );
        println!("  project     {}", index.project.display());
        println!(
            "  overlay     {} ({} points, {}, {:.2} s)",
            index.overlay_png.display(),
            drawn,
            index.backend,
            projection_s
        );
        println!("  index       {}", index_path.display());
    }
    Ok(())
}

/// Seconds of LiDAR data either side of the image time drawn in the overlay (the whole drive
/// would bury the picture under points the camera cannot see).
const OVERLAY_WINDOW_S: f64 = 1.0;

/// Project the first LiDAR's points near the image time into the middle image of the first
/// camera; draw them coloured by depth.
fn overlay(project_path: &Path, out: &Path, gpu: Option<&GpuContext>) -> anyhow::Result<(PathBuf, String, usize, f64)> {
    let project = Project::load(project_path)?;
    let trajectory = project_trajectory(&project)?;
    let cam_spec = project.cameras.first().context("project has no camera")?;
    let camera = camera_from_spec(&cam_spec.name, &cam_spec.model)?;
    let times = cam_spec.read_image_times()?;
    let image_time = times.get(times.len() / 2).context("camera has no images")?;
    let camera_from_world = image_camera_from_world(&trajectory, cam_spec, image_time.time_s)?;
    let lidar = project.lidars.first().context("project has no LiDAR")?;
    let mut points = Vec::new();
    for path in &lidar.paths {
        let mut reader = open_point_cloud(path)?;
        while let Some(chunk) = reader.next_chunk(1 << 20)? {
            let times = chunk.gps_time_s.as_deref().context("LiDAR file has no GPS time")?;
            let near = |t: f64| (t - image_time.time_s).abs() <= OVERLAY_WINDOW_S;
            points.extend(chunk.positions_m.iter().zip(times).filter(|(_, t)| near(**t)).map(|(p, _)| *p));
        }
    }
    let t0 = Instant::now();
    let pipeline = gpu.map(ProjectPointsPipeline::new).transpose()?;
    let projected = project_world_points(gpu.zip(pipeline.as_ref()), &camera, &camera_from_world, &points)?;
    let projection_s = t0.elapsed().as_secs_f64();
    let image_path = cam_spec.images.join(&image_time.image);
    let mut img = image::open(&image_path).with_context(|| format!("cannot read {}", image_path.display()))?.to_rgb8();
    let drawn = georay::report::overlay::draw_depth_dots(&mut img, &projected, 2.0, 50.0, 2);
    let png = out.join(format!("overlay_{}_{}", cam_spec.name, image_time.image));
    write_atomically(&png, |f| {
        img.write_to(f, image::ImageFormat::Png).map_err(|e| georay::Error::io(&png, std::io::Error::other(e)))
    })?;
    Ok((png, format!("{}/{}", cam_spec.name, image_time.image), drawn, projection_s))
}
