//! `georay intersect PROJECT.toml --obs CAMERA/IMAGE:U,V --obs ...`: least-squares ray intersection.

use std::path::PathBuf;

use georay::fusion::image_catalog::ImageCatalog;
use georay::fusion::intersect::{intersect, IntersectOptions, Observation};
use georay::fusion::sensors::project_trajectory;
use georay::project::Project;
use georay::report::snapshots::{read_points_near, render_solution_view, write_intersection_snapshots, RaySnapshot};
use georay::Backend;

/// LiDAR points within this distance of the solution go into the 3D view, metres.
const VIEW_RADIUS_M: f64 = 30.0;
/// The 3D view's eye sits this far behind the solution (and 0.6 times that above), metres.
const VIEW_DISTANCE_M: f32 = 18.0;
/// The 3D view's size, pixels.
const VIEW_SIZE_PX: [u32; 2] = [1280, 720];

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
    /// solution_3d.png (the solution among the first LiDAR's points, GPU needed).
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
        Backend::Gpu => Ok(georay::gpu::GpuContext::new()?),
        Backend::Auto => georay::gpu::GpuContext::new().map_err(|e| format!("no GPU for the 3D view: {e}")),
    };
    let lidar = project.lidars.first().and_then(|l| l.paths.first());
    match (context, lidar) {
        (Err(why), _) => out.view_3d_skipped = Some(why),
        (Ok(_), None) => out.view_3d_skipped = Some("the project has no LiDAR file".into()),
        (Ok(ctx), Some(path)) => {
            let solution = result.point_in_world;
            let points = read_points_near(path, solution, VIEW_RADIUS_M)?;
            let centres: Vec<glam::DVec3> = result
                .rays
                .iter()
                .filter_map(|r| catalog.find(&r.camera, &r.image))
                .map(|i| catalog.images[i].center_in_world)
                .collect();
            let mean = centres.iter().copied().sum::<glam::DVec3>() / centres.len().max(1) as f64;
            let toward = (solution - mean).as_vec3();
            let label = format!("solution ({:.2}, {:.2}, {:.2})", solution.x, solution.y, solution.z);
            let renderer = georay_render::PointCloudRenderer::new(&ctx.device);
            let view = render_solution_view(
                &renderer,
                &ctx.device,
                &ctx.queue,
                &points,
                toward,
                VIEW_DISTANCE_M,
                VIEW_SIZE_PX,
                &label,
            )?;
            let png = dir.join("solution_3d.png");
            georay::report::snapshots::save_png(&png, &view.image)?;
            out.view_3d = Some(png);
            out.view_3d_solution_px = view.solution_px.map(|p| p.to_array());
            out.view_3d_label_box =
                Some([view.label.x, view.label.y, view.label.width as i32, view.label.height as i32]);
        }
    }
    Ok(out)
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let observations = args.observations.iter().map(|o| Observation::parse(o)).collect::<Result<Vec<_>, _>>()?;
    let project = Project::load(&args.project)?;
    let trajectory = project_trajectory(&project)?;
    let catalog = ImageCatalog::from_project(&project, &trajectory)?;
    let options = IntersectOptions { pixel_sigma_px: args.pixel_sigma_px, ..Default::default() };
    let result = intersect(&catalog, &observations, &options)?;
    let snapshots = match &args.snapshot {
        Some(dir) => Some(write_snapshots(&args, dir, &project, &catalog, &result)?),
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
