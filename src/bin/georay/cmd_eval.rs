//! `georay eval GT EST...`: ATE / RPE / KITTI drift of estimates against a ground truth (evo's definitions).

use std::path::{Path, PathBuf};

use anyhow::Context;
use georay::eval::{
    evaluate, read_pose_series, write_aligned_estimate, AlignMode, AssociationOptions, DeltaUnit, EvalOptions,
    EvalSummary, GravityAxis, PoseRelation, RpeOptions,
};
use rayon::prelude::*;

#[derive(Clone, Copy, clap::ValueEnum)]
enum Align {
    /// Compare as given (evo's default).
    None,
    /// First estimate pose onto the first reference pose (evo --align_origin).
    Origin,
    /// Yaw about the gravity axis + translation, scale 1 (for gravity-aware localisation).
    #[value(name = "4dof")]
    FourDof,
    /// Rotation + translation, Umeyama (evo -a).
    Se3,
    /// Rotation + translation + scale, Umeyama (evo -as; monocular estimates).
    Sim3,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum Relation {
    /// Translation part |t_E|, metres (evo trans_part, the default).
    Trans,
    /// Rotation part |R_E - I| (Frobenius), unitless (evo rot_part).
    Rot,
    /// Whole 4x4 |E - I| (Frobenius), unitless (evo full).
    Full,
    /// Rotation angle of R_E, degrees (evo angle_deg).
    AngleDeg,
    /// Rotation angle of R_E, radians (evo angle_rad).
    AngleRad,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum Unit {
    /// Frames (pairs of associated poses).
    Frames,
    /// Metres of travelled estimate path.
    M,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum Axis {
    X,
    Y,
    Z,
}

/// Arguments of `georay eval`.
#[derive(clap::Args)]
#[command(after_help = "Formats: TUM, KITTI (times from --ref-times/--est-times or a times.txt beside the \
file; without times two KITTI files pair by index), EuRoC CSV, SBET, georay CSV. Timed files pair each pose of \
the shorter file with the nearest time of the other within --t-max-diff (evo's rule). Statistics follow evo \
(APE error = est^-1 * ref; RPE over consecutive pairs delta apart); the KITTI metric follows the KITTI devkit \
(segments of 100..800 m starting every 10 frames; t_err in %, r_err in deg/100 m), on the aligned estimate. \
Per-axis errors are est - gt along the ground truth's x, y, z; yaw/pitch/roll errors are differences of the \
Euler angles R = R_gravity(yaw) R_b(pitch) R_a(roll) (a, b the horizontal axes: x, y for gravity z; z, x for \
gravity y), wrapped to [-180, 180) deg.")]
pub struct Args {
    /// Ground-truth (reference) trajectory.
    gt: PathBuf,
    /// One or more estimated trajectories (several give a table).
    #[arg(required = true)]
    est: Vec<PathBuf>,
    /// Alignment of each estimate to the ground truth before the errors are computed.
    #[arg(long, value_enum, default_value = "none")]
    align: Align,
    /// Compute the alignment from the first N associated poses only (evo --n_to_align).
    #[arg(long, value_name = "N")]
    n_align: Option<usize>,
    /// Largest time difference of an associated pair, seconds.
    #[arg(long, value_name = "S", default_value_t = 0.01)]
    t_max_diff: f64,
    /// Time added to the estimate's stamps before association, seconds.
    #[arg(long, value_name = "S", default_value_t = 0.0)]
    t_offset: f64,
    /// RPE delta between the two poses of a pair, in --rpe-unit.
    #[arg(long, value_name = "D", default_value_t = 1.0)]
    rpe_delta: f64,
    /// Unit of --rpe-delta.
    #[arg(long, value_enum, default_value = "frames")]
    rpe_unit: Unit,
    /// Which scalar of the error pose the APE and RPE statistics are of.
    #[arg(long, value_enum, default_value = "trans")]
    pose_relation: Relation,
    /// Also compute the KITTI odometry metric (drift per 100..800 m segment).
    #[arg(long)]
    kitti_metric: bool,
    /// The world's vertical axis for 4dof and yaw/pitch/roll (y for KITTI camera-frame ground truth).
    #[arg(long, value_enum, default_value = "z")]
    gravity_axis: Axis,
    /// Times file (one time in seconds per line) for a KITTI ground truth.
    #[arg(long, value_name = "FILE")]
    ref_times: Option<PathBuf>,
    /// Times file for KITTI estimates (applies to every EST).
    #[arg(long, value_name = "FILE")]
    est_times: Option<PathBuf>,
    /// Write the aligned estimate (associated poses, the estimate's format) here, atomically (one EST only);
    /// an existing file is replaced (never an input).
    #[arg(long, value_name = "FILE")]
    aligned_out: Option<PathBuf>,
    /// Write PNG plots per estimate into this folder: top view, APE over time and distance,
    /// per-axis errors, RPE (and KITTI drift per segment length).
    #[arg(long, value_name = "DIR")]
    plots: Option<PathBuf>,
    /// Print JSON (an array when several estimates are given) instead of a table.
    #[arg(long)]
    json: bool,
}

fn options(args: &Args) -> EvalOptions {
    EvalOptions {
        align: match args.align {
            Align::None => AlignMode::None,
            Align::Origin => AlignMode::Origin,
            Align::FourDof => AlignMode::FourDof,
            Align::Se3 => AlignMode::Se3,
            Align::Sim3 => AlignMode::Sim3,
        },
        n_align: args.n_align,
        association: AssociationOptions { max_diff_s: args.t_max_diff, est_offset_s: args.t_offset },
        relation: match args.pose_relation {
            Relation::Trans => PoseRelation::Trans,
            Relation::Rot => PoseRelation::Rot,
            Relation::Full => PoseRelation::Full,
            Relation::AngleDeg => PoseRelation::AngleDeg,
            Relation::AngleRad => PoseRelation::AngleRad,
        },
        rpe: RpeOptions {
            delta: args.rpe_delta,
            unit: match args.rpe_unit {
                Unit::Frames => DeltaUnit::Frames,
                Unit::M => DeltaUnit::Metres,
            },
        },
        kitti_metric: args.kitti_metric,
        gravity: match args.gravity_axis {
            Axis::X => GravityAxis::X,
            Axis::Y => GravityAxis::Y,
            Axis::Z => GravityAxis::Z,
        },
    }
}

pub fn run(args: Args) -> anyhow::Result<()> {
    if args.aligned_out.is_some() && args.est.len() > 1 {
        anyhow::bail!("--aligned-out takes one estimate; {} were given", args.est.len());
    }
    if let Some(out) = &args.aligned_out {
        let mut inputs: Vec<&Path> = vec![&args.gt];
        inputs.extend(args.est.iter().map(PathBuf::as_path));
        inputs.extend(args.ref_times.as_deref().into_iter().chain(args.est_times.as_deref()));
        georay::io::check_output(out, &inputs)?;
    }
    let options = options(&args);
    // Every file at once: parsing text is most of the time.
    let (reference, estimates) = rayon::join(
        || read_pose_series(&args.gt, args.ref_times.as_deref()),
        || {
            args.est
                .par_iter()
                .map(|path| (path, read_pose_series(path, args.est_times.as_deref())))
                .collect::<Vec<_>>()
        },
    );
    let reference = reference.with_context(|| format!("cannot read the ground truth {}", args.gt.display()))?;
    let mut summaries = Vec::new();
    for (est_path, estimate) in estimates {
        let estimate = estimate.with_context(|| format!("cannot read the estimate {}", est_path.display()))?;
        let evaluation = evaluate(&reference, &estimate, &options)
            .with_context(|| format!("cannot evaluate {}", est_path.display()))?;
        if let Some(out) = &args.aligned_out {
            write_aligned_estimate(out, &estimate, &evaluation)?;
        }
        if let Some(dir) = &args.plots {
            std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
            let stem = est_path.file_stem().and_then(|s| s.to_str()).unwrap_or("estimate");
            georay::report::eval_plots::write_eval_plots(dir, stem, &evaluation, options.gravity)?;
        }
        summaries.push(evaluation.summary);
    }
    if args.json {
        let text = if summaries.len() == 1 {
            serde_json::to_string_pretty(&summaries[0])?
        } else {
            serde_json::to_string_pretty(&summaries)?
        };
        return crate::emit(&text);
    }
    crate::emit(&table(&summaries))
}

/// A fixed-width table: one row per estimate, then per-axis and attitude lines.
fn table(summaries: &[EvalSummary]) -> String {
    let Some(first) = summaries.first() else { return String::new() };
    let mut out = format!(
        "ground truth {}  (align {:?}, APE/RPE of {:?} in {}, RPE delta {} {:?})\n",
        first.reference,
        first.alignment.mode,
        first.ape.pose_relation,
        first.ape.unit,
        first.rpe.delta.delta,
        first.rpe.delta.unit
    );
    let kitti = summaries.iter().any(|s| s.kitti.is_some());
    out += &format!(
        "{:<28} {:>7} {:>9} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}",
        "estimate", "pairs", "scale", "ATE rmse", "mean", "median", "std", "min", "max", "RPE rmse", "RPE mean"
    );
    if kitti {
        out += &format!(" {:>8} {:>14}", "t_err %", "r_err deg/100m");
    }
    out.push('\n');
    for s in summaries {
        let name = Path::new(&s.estimate).file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let a = &s.ape.stats;
        out += &format!(
            "{:<28} {:>7} {:>9.6} {:>10.6} {:>10.6} {:>10.6} {:>10.6} {:>10.6} {:>10.6} {:>10.6} {:>10.6}",
            name,
            s.pairs,
            s.alignment.scale,
            a.rmse,
            a.mean,
            a.median,
            a.std,
            a.min,
            a.max,
            s.rpe.stats.rmse,
            s.rpe.stats.mean
        );
        if let Some(k) = &s.kitti {
            out += &format!(" {:>8.4} {:>14.4}", k.average.t_err_percent, k.average.r_err_deg_per_100m);
        }
        out.push('\n');
    }
    for s in summaries {
        let name = Path::new(&s.estimate).file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let [x, y, z] = s.ape.per_axis_m;
        let at = &s.ape.attitude;
        out += &format!(
            "{name}: per-axis RMSE/MAE m  x {:.6}/{:.6}  y {:.6}/{:.6}  z {:.6}/{:.6};  RMSE/MAE deg  yaw {:.4}/{:.4}  \
             pitch {:.4}/{:.4}  roll {:.4}/{:.4};  alignment yaw {:.4} deg\n",
            x.rmse, x.mae, y.rmse, y.mae, z.rmse, z.mae, at.yaw_deg.rmse, at.yaw_deg.mae, at.pitch_deg.rmse,
            at.pitch_deg.mae, at.roll_deg.rmse, at.roll_deg.mae, s.alignment_yaw_deg
        );
        if let Some(k) = &s.kitti {
            for d in &k.per_length {
                out += &format!(
                    "{name}: KITTI {:>3.0} m  {:>5} segments  t_err {:.4} %  r_err {:.4} deg/100m\n",
                    d.length_m, d.segments, d.t_err_percent, d.r_err_deg_per_100m
                );
            }
        }
    }
    out.trim_end().to_string()
}
