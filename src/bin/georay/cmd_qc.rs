//! `georay qc PROJECT.toml`: calibration QC of the delivered project against a truth (the
//! simulator's ground_truth/ beside the project, or --truth-dir): report.json and one PNG per
//! camera (check points true vs backprojected on the camera's busiest image, per-image bar chart).

use std::path::{Path, PathBuf};

use anyhow::Context;

use georay::fusion::image_catalog::ImageCatalog;
use georay::fusion::qc::{
    calibration_qc, lane_dash_corners, qc_pairs, read_check_points, read_true_calibration, sim_calibration_qc,
    with_camera_mountings, CheckPoint, QcOptions,
};
use georay::fusion::sensors::project_trajectory;
use georay::project::Project;
use georay::report::qc_panel::write_qc_pngs;
use georay::trajectory::{read_trajectory, ReadOptions, TrajectoryFormat};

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
    /// Output folder for report.json and the PNGs (existing ones are replaced).
    #[arg(long, default_value = "qc")]
    out: PathBuf,
    /// Only images within this distance of a check point are compared, metres.
    #[arg(long, default_value_t = 60.0)]
    max_range_m: f64,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    georay::io::check_output_dir(&args.out)?;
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

    let pairs = qc_pairs(&delivered, &truth, &check_points, &options)?;
    let pngs = write_qc_pngs(&delivered, &pairs.pairs, &args.out)?;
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
