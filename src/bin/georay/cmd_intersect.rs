//! `georay intersect PROJECT.toml --obs CAMERA/IMAGE:U,V --obs ...`: least-squares ray intersection.

use std::path::PathBuf;

use georay::fusion::image_catalog::ImageCatalog;
use georay::fusion::intersect::{intersect, IntersectOptions, Observation};
use georay::fusion::sensors::project_trajectory;
use georay::project::Project;
use georay::report::snapshots::{write_intersection_snapshots, RaySnapshot};
use georay::report::solution_view::write_solution_view;
use georay::Backend;

use crate::device::Device;

/// Arguments of `georay intersect`.
#[derive(clap::Args)]
pub struct Args {
    /// Project file (TOML).
    project: PathBuf,
    /// A pixel measurement CAMERA/IMAGE:U,V (OpenCV pixel convention); at least two.
    #[arg(long = "obs", required = true)]
    observations: Vec<String>,
    /// 1-sigma pixel noise of the measurements; default: estimated from the residuals.
    #[arg(long)]
    pixel_sigma_px: Option<f64>,
    /// Folder for one PNG per measured image (measurement red, solution re-projected cyan) and
    /// solution_3d.png (the solution among the first LiDAR's points, GPU needed); existing files
    /// of the same names are replaced.
    #[arg(long)]
    snapshot: Option<PathBuf>,
    /// Backend of the 3D view: cpu skips it (the renderer is GPU only); auto takes any adapter.
    #[arg(long, value_enum, default_value = "auto")]
    backend: Backend,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// What `--snapshot` wrote.
#[derive(serde::Serialize)]
struct Snapshots {
    images: Vec<RaySnapshot>,
    /// The 3D view, or why there is none.
    view_3d: Option<PathBuf>,
    view_3d_skipped: Option<String>,
    /// Where the solution and its label landed in the 3D view (overlay pixels).
    view_3d_solution_px: Option<[f32; 2]>,
    view_3d_label_box: Option<[i32; 4]>,
}

fn write_snapshots(
    args: &Args,
    device: &Device,
    dir: &std::path::Path,
    project: &Project,
    catalog: &ImageCatalog,
    result: &georay::fusion::intersect::Intersection,
) -> anyhow::Result<Snapshots> {
    let images = write_intersection_snapshots(catalog, result, dir)?;
    let mut out =
        Snapshots { images, view_3d: None, view_3d_skipped: None, view_3d_solution_px: None, view_3d_label_box: None };
    let context = match args.backend {
        Backend::Cpu => Err("--backend cpu: the 3D view needs a GPU".to_string()),
        Backend::Gpu => Ok(device.get()?),
        Backend::Auto => device.get().map_err(|e| format!("no GPU for the 3D view: {e}")),
    };
    let lidar = project.lidars.first().and_then(|l| l.paths.first());
    match (context, lidar) {
        (Err(why), _) => out.view_3d_skipped = Some(why),
        (Ok(_), None) => out.view_3d_skipped = Some("the project has no LiDAR file".into()),
        (Ok(ctx), Some(path)) => {
            let view = write_solution_view(ctx, path, catalog, result, &dir.join("solution_3d.png"))?;
            out.view_3d = Some(view.png);
            out.view_3d_solution_px = view.solution_px;
            out.view_3d_label_box = Some(view.label_box);
        }
    }
    Ok(out)
}

pub fn run(args: Args, device: &Device) -> anyhow::Result<()> {
    if let Some(dir) = &args.snapshot {
        georay::io::check_output_dir(dir)?;
    }
    let observations = args.observations.iter().map(|o| Observation::parse(o)).collect::<Result<Vec<_>, _>>()?;
    let project = Project::load(&args.project)?;
    let trajectory = project_trajectory(&project)?;
    let catalog = ImageCatalog::from_project(&project, &trajectory)?;
    let options = IntersectOptions { pixel_sigma_px: args.pixel_sigma_px, ..Default::default() };
    let result = intersect(&catalog, &observations, &options)?;
    let snapshots = match &args.snapshot {
        Some(dir) => Some(write_snapshots(&args, device, dir, &project, &catalog, &result)?),
        None => None,
    };
    if args.json {
        #[derive(serde::Serialize)]
        struct Out<'a> {
            #[serde(flatten)]
            result: &'a georay::fusion::intersect::Intersection,
            #[serde(skip_serializing_if = "Option::is_none")]
            snapshots: Option<&'a Snapshots>,
        }
        return crate::emit(&serde_json::to_string_pretty(&Out { result: &result, snapshots: snapshots.as_ref() })?);
    }
    let p = result.point_in_world;
    crate::emit(&format!("point ({:.4}, {:.4}, {:.4}) m from {} rays", p.x, p.y, p.z, result.rays.len()))?;
    if let Some(s) = result.std_dev_m {
        crate::emit(&format!("  std dev ({:.4}, {:.4}, {:.4}) m", s.x, s.y, s.z))?;
    }
    crate::emit(&format!(
        "  intersection angle {:.2} deg, condition number {:.3e}, rms residual {:.3} px, max {:.3} px",
        result.intersection_angle_rad.to_degrees(),
        result.condition_number,
        result.rms_residual_px,
        result.max_residual_px
    ))?;
    for ray in &result.rays {
        let residual = ray.residual_px.map_or_else(
            || format!("not reprojected ({})", ray.reproject_reject.map_or("?", |r| r.as_str())),
            |r| format!("{r:.3} px"),
        );
        crate::emit(&format!(
            "  {}/{}: residual {residual}, {:.4} m from the ray",
            ray.camera, ray.image, ray.ray_distance_m
        ))?;
    }
    if let Some(s) = &snapshots {
        for image in &s.images {
            crate::emit(&format!("  snapshot {}: {}", image.image, image.png.display()))?;
        }
        match (&s.view_3d, &s.view_3d_skipped) {
            (Some(png), _) => crate::emit(&format!("  3D view: {}", png.display()))?,
            (None, Some(why)) => crate::emit(&format!("  3D view skipped: {why}"))?,
            _ => {}
        }
    }
    if result.degenerate {
        crate::emit("  WARNING: degenerate geometry (near-parallel rays): the point is unreliable")?;
    }
    Ok(())
}
