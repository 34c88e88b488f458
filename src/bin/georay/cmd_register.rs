//! `georay register SOURCE TARGET`: multi-scale ICP of two point clouds; prints `target_from_source`.

use std::path::PathBuf;

use anyhow::Context;
use georay::geometry::{matrix_text, pose_from_matrix_text, Pose};
use georay::registration::{
    register, CoarseNormals, IcpConfig, IcpMethod, MultiScaleConfig, OutlierConfig, Registration,
};

use crate::exit_code::{self, Exit};

/// The ICP error metric on the command line.
#[derive(Clone, Copy, clap::ValueEnum)]
enum Method {
    /// Point-to-plane (falls back to point-to-point when the target's normals are unusable).
    Plane,
    /// Point-to-point.
    Point,
}

/// Where the coarser stages' target normals come from, on the command line.
#[derive(Clone, Copy, clap::ValueEnum)]
enum CoarseNormalsArg {
    /// k-NN normals of each stage's own downsampled target.
    Estimated,
    /// Count-weighted means of the finest stage's normals.
    Averaged,
}

/// Arguments of `georay register`.
#[derive(clap::Args)]
pub struct Args {
    /// Cloud to move (PLY, PCD, LAS/LAZ, KITTI .bin), sensor frame.
    source: PathBuf,
    /// Cloud to align to.
    target: PathBuf,
    /// Initial target_from_source: a file with a 4x4 (or 3x4) row-major matrix; identity if absent.
    #[arg(long)]
    init: Option<PathBuf>,
    /// Error metric.
    #[arg(long, value_enum, default_value = "plane")]
    method: Method,
    /// Base voxel edge in metres; the stages use 2.5, 1.5 and 1.0 times it.
    #[arg(long, default_value_t = 0.25)]
    voxel_m: f64,
    /// The final stage's max correspondence distance, in multiples of its voxel edge.
    #[arg(long, default_value_t = 3.0)]
    correspondence_per_voxel: f64,
    /// The coarser stages' max correspondence distance, in multiples of each stage's voxel edge
    /// (a wider reach there widens the basin of large initial errors).
    #[arg(long, default_value_t = georay::registration::COARSE_CORRESPONDENCE_PER_VOXEL)]
    coarse_correspondence_per_voxel: f64,
    /// Where the coarser stages' target normals come from: `estimated` from each stage's own
    /// downsampled cloud (10 nearest neighbours), or `averaged` from the finest stage's normals
    /// (no neighbour search per stage; faster, a narrower basin).
    #[arg(long, value_enum, default_value = "estimated")]
    coarse_normals: CoarseNormalsArg,
    /// ICP iterations at most, per stage.
    #[arg(long, default_value_t = 50)]
    max_iterations: usize,
    /// Huber kernel threshold on the ICP residual, metres (robust to outliers); off if absent.
    #[arg(long)]
    huber_m: Option<f64>,
    /// Statistical outlier removal on the finest target cloud: drop points whose mean distance to their
    /// 8 nearest neighbours exceeds the cloud's mean by this many standard deviations; 0 = off.
    #[arg(long, default_value_t = 3.0)]
    outlier_std: f64,
    /// Where the ICP iterations run (neighbours and normal-equation sums; the GPU keeps both clouds resident).
    #[arg(long, value_enum, default_value = "auto")]
    backend: georay::Backend,
    /// Also write the source cloud moved into the target frame (every point and attribute; .las, .laz,
    /// .ply or .bin by extension), atomically; an existing file is replaced (never an input).
    #[arg(long, value_name = "FILE")]
    aligned_out: Option<PathBuf>,
    /// The least fitness (share of source points with a target point within the final
    /// correspondence distance) of a usable result. Below it the status is `low_fitness` and the run
    /// exits non-zero: a start far off (e.g. 20-30 deg of yaw) can settle in a wrong local minimum
    /// whose iterations converge but that matches only about half of the points. 0 = no check.
    #[arg(long, default_value_t = 0.6)]
    min_fitness: f64,
    /// Exit 0 even when ICP did not converge or its fitness is below --min-fitness (the result is
    /// printed either way; by default such a run exits non-zero).
    #[arg(long)]
    allow_unconverged: bool,
    /// Exit non-zero when the geometry leaves a direction unconstrained (e.g. a corridor's axis);
    /// by default that is a warning and `"status": "degenerate"`.
    #[arg(long)]
    fail_on_degenerate: bool,
    /// Print a JSON object instead of text.
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args, device: &crate::device::Device) -> anyhow::Result<()> {
    if !(0.0..=1.0).contains(&args.min_fitness) {
        return Err(
            georay::Error::InvalidInput(format!("--min-fitness must be in [0, 1], got {}", args.min_fitness)).into()
        );
    }
    if let Some(out) = &args.aligned_out {
        georay::io::point_cloud_output_format(out).context("--aligned-out")?;
        georay::io::check_output(out, &[&args.source, &args.target]).context("--aligned-out")?;
    }
    let read =
        |path: &PathBuf| georay::io::read_point_cloud(path).with_context(|| format!("cannot read {}", path.display()));
    // Both files at once (this also starts rayon's workers before the registration is timed).
    let (source, target) = rayon::join(|| read(&args.source), || read(&args.target));
    let (source_cloud, target) = (source?, target?.positions_m);
    let source = &source_cloud.positions_m;
    let init = match &args.init {
        Some(path) => {
            let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
            pose_from_matrix_text(&text).with_context(|| format!("{}: bad initial matrix", path.display()))?
        }
        None => Pose::IDENTITY,
    };
    let method = match args.method {
        Method::Plane => IcpMethod::PointToPlane,
        Method::Point => IcpMethod::PointToPoint,
    };
    let config = MultiScaleConfig {
        voxel_m: args.voxel_m,
        correspondence_per_voxel: args.correspondence_per_voxel,
        coarse_correspondence_per_voxel: args.coarse_correspondence_per_voxel,
        coarse_normals: match args.coarse_normals {
            CoarseNormalsArg::Estimated => CoarseNormals::Estimated,
            CoarseNormalsArg::Averaged => CoarseNormals::Averaged,
        },
        icp: IcpConfig {
            method,
            huber_delta_m: args.huber_m,
            max_iterations: args.max_iterations,
            ..IcpConfig::default()
        },
        outliers: (args.outlier_std > 0.0)
            .then_some(OutlierConfig { std_ratio: args.outlier_std, ..OutlierConfig::default() }),
        ..MultiScaleConfig::default()
    };
    let backend = device.resolve(args.backend)?;
    let start = std::time::Instant::now();
    let Registration { result, timings } =
        register(source, &target, init, &config, backend).context("registration failed")?;
    let elapsed_s = start.elapsed().as_secs_f64();
    let source_points = source.len();
    if let Some(out) = &args.aligned_out {
        let mut aligned = source_cloud;
        for p in &mut aligned.positions_m {
            *p = result.target_from_source.transform_point(*p);
        }
        // The aligned cloud is in the target's frame: it carries the target's CRS records.
        let crs =
            georay::io::open_point_cloud(&args.target)?.las_info().map(|i| i.crs_vlrs.clone()).unwrap_or_default();
        georay::io::write_point_cloud_with_crs(out, &aligned, &crs)
            .with_context(|| format!("cannot write {}", out.display()))?;
    }
    let matrix = matrix_text(&result.target_from_source);
    let low_fitness = result.fitness < args.min_fitness;
    let status = match (result.converged, low_fitness, result.degenerate) {
        (false, _, _) => "not_converged",
        (true, true, _) => "low_fitness",
        (true, false, true) => "degenerate",
        (true, false, false) => "ok",
    };
    if args.json {
        let rows: Vec<Vec<f64>> =
            matrix.lines().map(|l| l.split_whitespace().filter_map(|v| v.parse().ok()).collect()).collect();
        let v = serde_json::json!({
            "source": args.source, "target": args.target,
            "source_points": source_points, "target_points": target.len(),
            "backend": if backend.kernel_device().is_some() { "gpu" } else { "cpu" },
            "status": status, "target_from_source_matrix": rows, "result": result, "elapsed_s": elapsed_s,
            "preprocess_s": timings.preprocess_s, "icp_s": timings.icp_s, "timings": timings,
            "aligned_out": args.aligned_out,
        });
        crate::emit(&serde_json::to_string_pretty(&v)?)?;
    } else {
        crate::emit(&format!("target_from_source\n{}", matrix.trim_end()))?;
        crate::emit(&format!(
            "method           {:?}\nfitness          {:.4}\ninlier rmse      {:.4} m\niterations       {}\n\
             correspondences  {}\nconverged        {}\ndegenerate       {} (min eigenvalue {:.3e}, translation \
             condition {:.3})\n\
             elapsed          {:.3} s (preprocess {:.3} s, ICP {:.3} s)",
            result.method_used,
            result.fitness,
            result.inlier_rmse_m,
            result.iterations,
            result.correspondences,
            result.converged,
            result.degenerate,
            result.degeneracy_min_eigenvalue,
            result.translation_condition,
            elapsed_s,
            timings.preprocess_s,
            timings.icp_s
        ))?;
    }
    let axis = result.weakest_translation_axis;
    if result.degenerate {
        tracing::warn!(
            "the geometry leaves a direction unconstrained (translation condition {:.2e}; weakest translation \
             axis ({:.2}, {:.2}, {:.2}) in the target frame): a corridor, tunnel or single plane? The pose along it \
             is the initial guess's, not a measurement",
            result.translation_condition,
            axis.x,
            axis.y,
            axis.z
        );
    }
    let nothing_usable = |message: String| Exit { code: exit_code::NOTHING_PRODUCED, message };
    if !result.converged && !args.allow_unconverged {
        return Err(nothing_usable(format!(
            "ICP did not converge in {} iterations (fitness {:.3}): the clouds may barely overlap or the initial \
             guess is too far off (try --init, a larger --voxel-m or --correspondence-per-voxel); \
             --allow-unconverged accepts the result",
            result.iterations, result.fitness
        ))
        .into());
    }
    if result.converged && low_fitness {
        let message = format!(
            "ICP converged, but only {:.1} % of the source points have a target point within the final \
             correspondence distance (--min-fitness {}): a wrong local minimum (try a closer --init) or clouds \
             that barely overlap",
            100.0 * result.fitness,
            args.min_fitness
        );
        if !args.allow_unconverged {
            return Err(nothing_usable(format!("{message}; --allow-unconverged accepts the result")).into());
        }
        tracing::warn!("{message}");
    }
    if result.degenerate && args.fail_on_degenerate {
        return Err(nothing_usable("degenerate registration (--fail-on-degenerate)".into()).into());
    }
    Ok(())
}
