//! `georay backproject PROJECT.toml --point X,Y,Z`: every image that sees a 3D point, nearest first.

use std::path::PathBuf;

use anyhow::Context;
use glam::DVec3;

use georay::fusion::backproject::{backproject_in, BackprojectOptions};
use georay::fusion::image_catalog::ImageCatalog;
use georay::fusion::sensors::project_trajectory;
use georay::project::Project;
use georay::report::snapshots::{write_backprojection_snapshots, write_marked_snapshot, BackprojectionSnapshots};

/// Arguments of `georay backproject`.
#[derive(clap::Args)]
pub struct Args {
    /// Project file(s) (TOML): several datasets (dates, platforms) in one mapping frame are
    /// searched together; their cameras are then named DATASET/CAMERA.
    #[arg(required = true)]
    projects: Vec<PathBuf>,
    /// The point in the mapping frame, metres: X,Y,Z.
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
    point: DVec3,
    /// Only images whose centre is within this distance of the point, metres.
    #[arg(long, default_value_t = 100.0)]
    max_range_m: f64,
    /// Folder for closest.png (the nearest image, point marked in magenta and labelled) and
    /// strip.png (the following images of that camera); a path ending in .png gets only the
    /// marked nearest image. Existing files are replaced (never an input image).
    #[arg(long)]
    snapshot: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

fn is_png(path: &std::path::Path) -> bool {
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case("png"))
}

pub fn parse_point(text: &str) -> Result<DVec3, String> {
    let values: Vec<f64> =
        text.split(',').map(|v| v.trim().parse::<f64>()).collect::<Result<_, _>>().map_err(|e| e.to_string())?;
    match values.as_slice() {
        &[x, y, z] if x.is_finite() && y.is_finite() && z.is_finite() => Ok(DVec3::new(x, y, z)),
        _ => Err(format!("expected three finite numbers X,Y,Z, got '{text}'")),
    }
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let inputs: Vec<&std::path::Path> = args.projects.iter().map(PathBuf::as_path).collect();
    match &args.snapshot {
        Some(png) if is_png(png) => georay::io::check_output(png, &inputs)?,
        Some(dir) => georay::io::check_output_dir(dir)?,
        None => {}
    }
    let mut loaded = Vec::new();
    for path in &args.projects {
        let project = Project::load(path)?;
        let trajectory = project_trajectory(&project)?;
        loaded.push((project, trajectory));
    }
    let catalog = ImageCatalog::from_projects(&loaded)?;
    let options = BackprojectOptions { max_range_m: args.max_range_m, ..Default::default() };
    let result = backproject_in(&catalog, args.point, &options)?;
    let mut snapshots: Option<BackprojectionSnapshots> = None;
    match (&args.snapshot, result.hits.first()) {
        (Some(out), Some(hit)) if is_png(out) => {
            let camera = catalog.camera_of(hit.image_index).context("hit names no camera")?;
            let image_path = camera.images_dir.join(&hit.image);
            georay::io::check_output(out, &[&image_path])?;
            write_marked_snapshot(&image_path, hit.pixel, out)
                .with_context(|| format!("cannot write snapshot of {}", image_path.display()))?;
        }
        (Some(dir), Some(_)) => {
            snapshots = write_backprojection_snapshots(&catalog, &result, dir)
                .with_context(|| format!("cannot write snapshots into {}", dir.display()))?;
            if let Some(s) = &snapshots {
                let text = serde_json::to_string_pretty(s)?;
                let path = dir.join("snapshots.json");
                georay::io::write_bytes_atomically(&path, text.as_bytes())?;
            }
        }
        _ => {}
    }
    if args.json {
        #[derive(serde::Serialize)]
        struct Out<'a> {
            #[serde(flatten)]
            result: &'a georay::fusion::backproject::BackprojectionResult,
            #[serde(skip_serializing_if = "Option::is_none")]
            snapshots: Option<&'a BackprojectionSnapshots>,
        }
        let out = Out { result: &result, snapshots: snapshots.as_ref() };
        return crate::emit(&serde_json::to_string_pretty(&out)?);
    }
    let p = result.point_in_world;
    crate::emit(&format!(
        "point ({:.3}, {:.3}, {:.3}): seen in {} of {} images within {} m ({} images in the project)",
        p.x,
        p.y,
        p.z,
        result.hits.len(),
        result.candidate_images,
        args.max_range_m,
        result.total_images
    ))?;
    for hit in &result.hits {
        crate::emit(&format!(
            "  {}/{}  t={:.3} s  pixel ({:.2}, {:.2})  distance {:.2} m",
            hit.camera, hit.image, hit.time_s, hit.pixel.x, hit.pixel.y, hit.distance_m
        ))?;
    }
    if result.hits.is_empty() {
        crate::emit("  no image sees this point")?;
    }
    match (&args.snapshot, &snapshots) {
        (_, Some(s)) => {
            crate::emit(&format!("snapshot: {}", s.closest_png.display()))?;
            if let Some(strip) = &s.strip_png {
                crate::emit(&format!("strip of {} images: {}", s.strip_images.len(), strip.display()))?;
            }
        }
        (Some(out), None) if !result.hits.is_empty() => crate::emit(&format!("snapshot: {}", out.display()))?,
        _ => {}
    }
    Ok(())
}
