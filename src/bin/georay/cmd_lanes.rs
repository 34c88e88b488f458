//! `georay lanes`: lane-width QC: extract markings, widths and ROIs; draw ROI snapshots; score an
//! extraction against the simulator's truth.

use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::Subcommand;

use georay::apps::lanes::extract::{extract_lanes, read_lane_samples};
use georay::apps::lanes::LaneOptions;
use georay::project::Project;

/// Arguments of `georay lanes`.
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    command: LanesCommand,
}

#[derive(Subcommand)]
enum LanesCommand {
    /// Find lane markings in the project's LiDAR (intensity), lane widths every 20 cm and ROIs
    /// (narrow lanes, ambiguous markings); writes rois.json, rois.geojson, lanes.json,
    /// marking_points.laz and summary.json into --out (files of those names are replaced).
    Extract(ExtractArgs),
    /// Draw each ROI of an ROI file: a 3D view and every image that sees it, with the start/end
    /// pairs, centerline points and width scale bars; index.json and contact_sheet.png list them in
    /// driving order (files of those names in --out are replaced).
    Show(crate::cmd_lanes_show::ShowArgs),
    /// Score an extraction of a `georay sim --scene lanes` dataset against its truth.
    Score(ScoreArgs),
}

#[derive(clap::Args)]
struct ExtractArgs {
    /// Project file (TOML).
    project: PathBuf,
    /// Output folder (created).
    #[arg(long)]
    out: PathBuf,
    /// LiDAR of the project to use (default: the first).
    #[arg(long)]
    lidar: Option<String>,
    /// Lanes narrower than this are narrow-lane ROIs, feet (default 11 ft).
    #[arg(long, default_value_t = 11.0)]
    narrow_ft: f64,
    /// Points read per chunk (memory only; the answer does not change).
    #[arg(long, default_value_t = 1 << 20)]
    chunk_points: usize,
    /// Only returns within this range of the LiDAR are used, metres.
    #[arg(long, default_value_t = 30.0)]
    max_range_m: f64,
    /// Normalised intensity (asphalt = 1) from which a road point is a marking point.
    #[arg(long, default_value_t = 2.0)]
    marking_threshold: f64,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
struct ScoreArgs {
    /// The simulation folder (project.toml, ground_truth/).
    sim: PathBuf,
    /// The extraction folder (marking_points.laz, lanes.json, rois.json).
    extraction: PathBuf,
    /// The range gate the extraction used, metres.
    #[arg(long, default_value_t = 30.0)]
    max_range_m: f64,
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args, device: &crate::device::Device) -> anyhow::Result<()> {
    match args.command {
        LanesCommand::Extract(a) => extract(a),
        LanesCommand::Show(a) => crate::cmd_lanes_show::run(a, device),
        LanesCommand::Score(a) => score(a),
    }
}

fn extract(args: ExtractArgs) -> anyhow::Result<()> {
    anyhow::ensure!(args.narrow_ft.is_finite() && args.narrow_ft > 0.0, "--narrow-ft must be positive");
    georay::io::check_output_dir(&args.out)?;
    let project = Project::load(&args.project)?;
    let options = LaneOptions {
        chunk_points: args.chunk_points,
        max_range_m: args.max_range_m,
        marking_threshold: args.marking_threshold,
        narrow_threshold_m: args.narrow_ft * 0.3048,
        ..LaneOptions::default()
    };
    let bar = crate::progress::bar(!args.json);
    let found = extract_lanes(&project, args.lidar.as_deref(), &args.out, &options, &mut |done, total| {
        bar.set_length(total);
        bar.set_position(done);
    })?;
    bar.finish_and_clear();
    let s = &found.summary;
    if args.json {
        crate::emit(&serde_json::to_string_pretty(s)?)?;
    } else {
        crate::emit(&format!(
            "{} points read, {} on the road surface, {} marking points, {} lines, lanes {:?}",
            s.stream.points_read, s.ground_points, s.marking_points, s.lines, s.lanes
        ))?;
        crate::emit(&format!(
            "{} width samples ({} measured) over {:.0} m of trajectory; {} ROIs ({} narrow < {:.2} ft, {} ambiguous) -> {}",
            s.lane_samples,
            s.measured_lane_samples,
            s.trajectory_length_m,
            s.rois,
            s.narrow_rois,
            options.narrow_threshold_m / 0.3048,
            s.ambiguous_rois,
            args.out.join("rois.json").display()
        ))?;
        if s.stream.late_points > 0 || s.stream.outside_trajectory > 0 {
            crate::emit(&format!(
                "note: {} points outside the trajectory's time span and {} arriving after their tile was done were skipped",
                s.stream.outside_trajectory, s.stream.late_points
            ))?;
        }
    }
    if s.lane_samples == 0 {
        return Err(crate::exit_code::Exit {
            code: crate::exit_code::NOTHING_PRODUCED,
            message: format!(
                "no lane found: {} marking points formed {} lines, and no two lie a lane apart ({}-{} m)",
                s.marking_points, s.lines, options.lane_width_range_m[0], options.lane_width_range_m[1]
            ),
        }
        .into());
    }
    Ok(())
}

fn score(args: ScoreArgs) -> anyhow::Result<()> {
    use georay::sim::lanes_score::{score_lanes, score_marking_points};
    use georay::sim::lanes_truth::LanesTruth;
    let truth_path = args.sim.join("ground_truth/lanes_truth.json");
    let text = std::fs::read_to_string(&truth_path).with_context(|| format!("cannot read {}", truth_path.display()))?;
    let truth: LanesTruth =
        serde_json::from_str(&text).with_context(|| format!("{} is not a lanes truth file", truth_path.display()))?;
    let project = Project::load(&args.sim.join("project.toml"))?;
    let lidar = georay::apps::lanes::extract::pick_lidar(&project, None)?;
    let trajectory = georay::fusion::sensors::project_trajectory(&project)?;
    let truth_laz = args.sim.join("ground_truth").join(format!("{}_truth.laz", lidar.name));
    let marking = score_marking_points(
        &truth,
        &truth_laz,
        &args.extraction.join("marking_points.laz"),
        &trajectory,
        &lidar.mounting.mounting().body_from_sensor(),
        args.max_range_m,
    )?;
    let samples = read_lane_samples(&args.extraction.join("lanes.json"))?;
    let rois = read_rois_plain(&args.extraction.join("rois.json"))?;
    let score = score_lanes(&truth, marking, &samples, &rois);
    if args.json {
        return crate::emit(&serde_json::to_string_pretty(&score)?);
    }
    crate::emit(&format!(
        "marking points: F1 {:.2} % (precision {:.2} %, recall {:.2} %)\nwidth: median error {:.1} mm ({:.1} mm measured only, p95 {:.1} mm) over {} samples\nROIs: {:.1} % of {:.1} m true narrow/ambiguous length covered; {:.1} % of {:.1} m ROI length false",
        100.0 * score.marking_f1,
        100.0 * score.marking_precision,
        100.0 * score.marking_recall,
        1000.0 * score.median_width_error_m,
        1000.0 * score.median_width_error_measured_m,
        1000.0 * score.p95_width_error_m,
        score.width_samples,
        100.0 * score.roi_recall,
        score.true_roi_length_m,
        100.0 * score.false_roi_fraction,
        score.roi_length_m
    ))
}

/// rois.json as written by extract (the scorer needs no road check).
fn read_rois_plain(path: &Path) -> anyhow::Result<Vec<georay::apps::lanes::rois::Roi>> {
    #[derive(serde::Deserialize)]
    struct File {
        rois: Vec<georay::apps::lanes::rois::Roi>,
    }
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let file: File = serde_json::from_str(&text).with_context(|| format!("{} is not an ROI file", path.display()))?;
    Ok(file.rois)
}
