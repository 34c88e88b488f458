//! `georay qc PROJECT.toml`: calibration QC of the delivered project, on real data from a
//! check-point file with measured pixels (never reading a truth), or against a truth (the
//! simulator's ground_truth/ beside the project, or --truth-dir): report.json and one PNG per
//! camera (check points on the camera's busiest image, per-image bar chart).

use std::path::{Path, PathBuf};

use anyhow::Context;

use georay::fusion::check_point_file::{read_check_point_file, CheckPointFile};
use georay::fusion::image_catalog::ImageCatalog;
use georay::fusion::qc::{
    calibration_qc, lane_dash_corners, qc_pairs, read_true_calibration, sim_calibration_qc, with_camera_mountings,
    CheckPoint, QcOptions,
};
use georay::fusion::qc_observed::{observed_qc, ObservedQcOptions};
use georay::fusion::sensors::project_trajectory;
use georay::project::Project;
use georay::report::qc_panel::{write_keyed_qc_pngs, write_qc_pngs, MEASURED_KEY};
use georay::trajectory::{read_trajectory, ReadOptions, TrajectoryFormat};

/// Arguments of `georay qc`.
#[derive(clap::Args)]
pub struct Args {
    /// Project file (TOML) with the delivered calibration and trajectory.
    project: PathBuf,
    /// Check points. With measured pixels (JSON `observations` or CSV, see README "Check-point
    /// files"): QC on real data, no truth read. 3D points only (JSON array of {"name",
    /// "point_in_world": [x, y, z]}): QC against the truth. Default: the lane-dash corners of the
    /// truth folder's lanes.json.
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
    #[command(flatten)]
    tolerances: Tolerances,
}

/// Pass/fail tolerances of QC on measured check points (exit 5 when a check fails).
#[derive(clap::Args)]
pub struct Tolerances {
    /// Largest RMS reprojection residual per camera, pixels.
    #[arg(long, default_value_t = 2.0)]
    max_camera_rms_px: f64,
    /// An observation whose residual exceeds this is an outlier, pixels.
    #[arg(long, default_value_t = 5.0)]
    outlier_px: f64,
    /// Largest share of outlier observations (0..1).
    #[arg(long, default_value_t = 0.05)]
    max_outlier_fraction: f64,
    /// Largest distance of a point's multi-ray intersection from its surveyed position, metres.
    #[arg(long, default_value_t = 0.10)]
    max_point_error_m: f64,
    /// 1-sigma noise of the measured pixels, for the intersection covariance, pixels; an
    /// intersection whose largest standard deviation exceeds half of --max-point-error-m is weak
    /// geometry (reported, not held to the tolerance).
    #[arg(long, default_value_t = 1.0)]
    pixel_sigma_px: f64,
}

impl Tolerances {
    fn options(&self) -> anyhow::Result<ObservedQcOptions> {
        let positive = [
            ("--max-camera-rms-px", self.max_camera_rms_px),
            ("--outlier-px", self.outlier_px),
            ("--max-point-error-m", self.max_point_error_m),
            ("--pixel-sigma-px", self.pixel_sigma_px),
        ];
        for (flag, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(georay::Error::InvalidInput(format!("{flag} must be positive, got {v}")).into());
            }
        }
        if !(0.0..=1.0).contains(&self.max_outlier_fraction) {
            let v = self.max_outlier_fraction;
            return Err(georay::Error::InvalidInput(format!("--max-outlier-fraction must be in 0..1, got {v}")).into());
        }
        let mut options = ObservedQcOptions {
            max_camera_rms_px: self.max_camera_rms_px,
            outlier_px: self.outlier_px,
            max_outlier_fraction: self.max_outlier_fraction,
            max_point_error_m: self.max_point_error_m,
            ..ObservedQcOptions::default()
        };
        options.intersect.pixel_sigma_px = Some(self.pixel_sigma_px);
        Ok(options)
    }
}

/// QC on real data: the measured pixels of `file` against the delivered project only.
fn run_observed(args: &Args, project: &Project, file: &CheckPointFile) -> anyhow::Result<()> {
    let options = args.tolerances.options()?;
    let catalog = ImageCatalog::from_project(project, &project_trajectory(project)?)?;
    let report = observed_qc(file, &catalog, &options)?;
    std::fs::create_dir_all(&args.out).with_context(|| format!("cannot create {}", args.out.display()))?;
    let report_path = args.out.join("report.json");
    georay::sim::outputs::write_json(&report_path, &report)?;
    let pngs = write_keyed_qc_pngs(&catalog, &report.pixel_pairs(), &args.out, &MEASURED_KEY)?;
    if args.json {
        let out = serde_json::json!({ "report": report, "report_json": report_path, "pngs": pngs });
        crate::emit(&serde_json::to_string_pretty(&out)?)?;
    } else {
        let o = &report.overall;
        crate::emit(&format!(
            "QC on check points: {} points, {} observations ({} outliers), RMS {:.3} px, max {:.3} px, {} points intersected ({} well-determined)",
            report.check_points,
            report.observations,
            report.outliers,
            o.rms_px,
            o.max_px,
            report.points_intersected,
            report.points_well_determined
        ))?;
        for p in report.points.iter().filter(|p| p.not_intersected.is_some()) {
            crate::emit(&format!(
                "  point {}: not intersected ({})",
                p.point,
                p.not_intersected.as_deref().unwrap_or("")
            ))?;
        }
        for c in &report.checks {
            let mark = if c.passed { "pass" } else { "FAIL" };
            crate::emit(&format!("  [{mark}] {}: {:.4} (tolerance {} {})", c.name, c.value, c.tolerance, c.unit))?;
        }
        crate::emit(&format!("verdict: {}\nreport: {}", report.verdict, report_path.display()))?;
        for png in &pngs {
            crate::emit(&format!("chart: {}", png.display()))?;
        }
    }
    if !report.passed {
        return Err(crate::exit_code::Exit {
            code: crate::exit_code::QC_FAILED,
            message: format!(
                "QC failed ({} of {} checks)",
                report.checks.iter().filter(|c| !c.passed).count(),
                report.checks.len()
            ),
        }
        .into());
    }
    Ok(())
}

pub fn run(args: Args) -> anyhow::Result<()> {
    georay::io::check_output_dir(&args.out)?;
    let project = Project::load(&args.project)?;
    let file = args.check_points.as_deref().map(read_check_point_file).transpose()?;
    if let Some(file) = file.as_ref().filter(|f| f.has_observations) {
        return run_observed(&args, &project, file);
    }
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
        Some(_) => file.map(|f| f.check_points()).unwrap_or_default(),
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
