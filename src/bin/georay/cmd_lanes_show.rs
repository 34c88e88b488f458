//! `georay lanes show PROJECT.toml --rois ROIS --out DIR`: ROI snapshots in driving order.

use std::path::PathBuf;

use georay::apps::lanes::extract::pick_lidar;
use georay::apps::lanes::roi_file::read_roi_file;
use georay::apps::lanes::station::StationLine;
use georay::apps::lanes::visibility::ViewOptions;
use georay::fusion::image_catalog::ImageCatalog;
use georay::fusion::sensors::project_trajectory;
use georay::project::Project;
use georay::report::lanes_show::show_rois;

/// ROI points farther than this from the trajectory are "far from any road" (an error), metres.
const ROAD_REACH_M: f64 = 15.0;

/// Arguments of `georay lanes show`.
#[derive(clap::Args)]
pub struct ShowArgs {
    /// Project file (TOML).
    project: PathBuf,
    /// ROI file: rois.json of `georay lanes extract`, or a hand-edited one (validated: sizes,
    /// kinds, widths against their pairs, points within 15 m of the trajectory).
    #[arg(long)]
    rois: PathBuf,
    /// Output folder (created): roi_NNN/view_3d.png and one PNG per image that sees the ROI,
    /// index.json and contact_sheet.png.
    #[arg(long)]
    out: PathBuf,
    /// LiDAR of the project for the 3D views and occlusion (default: the first).
    #[arg(long)]
    lidar: Option<String>,
    /// Images whose centre is within this distance of the ROI are tried, metres.
    #[arg(long, default_value_t = 40.0)]
    max_range_m: f64,
    /// Print the index as JSON.
    #[arg(long)]
    json: bool,
}

pub fn run(args: ShowArgs, device: &crate::device::Device) -> anyhow::Result<()> {
    anyhow::ensure!(args.max_range_m.is_finite() && args.max_range_m > 0.0, "--max-range-m must be positive");
    georay::io::check_output_dir(&args.out)?;
    let project = Project::load(&args.project)?;
    let trajectory = project_trajectory(&project)?;
    let station = StationLine::from_trajectory(&trajectory, ROAD_REACH_M + 1.0)?;
    let rois = read_roi_file(&args.rois, &station, ROAD_REACH_M)?;
    if rois.is_empty() {
        return Err(crate::exit_code::Exit {
            code: crate::exit_code::NOTHING_PRODUCED,
            message: format!("{} holds no ROI: nothing to draw", args.rois.display()),
        }
        .into());
    }
    let lidar = pick_lidar(&project, args.lidar.as_deref())?;
    let catalog = ImageCatalog::from_project(&project, &trajectory)?;
    let ctx = device.get()?;
    std::fs::create_dir_all(&args.out)?;
    let bar = crate::progress::spinner(!args.json);
    let options = ViewOptions { max_range_m: args.max_range_m, ..ViewOptions::default() };
    let index = show_rois(ctx, &catalog, &lidar.paths, &rois, &args.out, &options, &mut |done, total| {
        bar.set_message(format!("ROI {done} of {total}"));
    })?;
    bar.finish_and_clear();
    let text = serde_json::to_string_pretty(&index)?;
    if args.json {
        return crate::emit(&text);
    }
    for r in &index.rois {
        let seen = match &r.note {
            Some(note) => note.clone(),
            None => format!("{} images", r.images.len()),
        };
        crate::emit(&format!("ROI {} {} station {:.1}-{:.1} m: {seen}", r.id, r.kind, r.station_m[0], r.station_m[1]))?;
    }
    crate::emit(&format!(
        "{} PNGs; index {}; contact sheet {}",
        index.pngs_written,
        args.out.join("index.json").display(),
        index.contact_sheet.display()
    ))
}
