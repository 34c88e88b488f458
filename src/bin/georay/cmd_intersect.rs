//! `georay intersect PROJECT.toml --obs CAMERA/IMAGE:U,V --obs ...`: least-squares ray intersection.

use std::path::PathBuf;

use georay::fusion::image_catalog::ImageCatalog;
use georay::fusion::intersect::{intersect, IntersectOptions, Observation};
use georay::fusion::sensors::project_trajectory;
use georay::project::Project;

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
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let observations = args.observations.iter().map(|o| Observation::parse(o)).collect::<Result<Vec<_>, _>>()?;
    let project = Project::load(&args.project)?;
    let trajectory = project_trajectory(&project)?;
    let catalog = ImageCatalog::from_project(&project, &trajectory)?;
    let options = IntersectOptions { pixel_sigma_px: args.pixel_sigma_px, ..Default::default() };
    let result = intersect(&catalog, &observations, &options)?;
    if args.json {
        return crate::emit(&serde_json::to_string_pretty(&result)?);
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
    if result.degenerate {
        crate::emit("  WARNING: degenerate geometry (near-parallel rays): the point is unreliable")?;
    }
    Ok(())
}
