//! `georay sim`: write a synthetic mobile-mapping dataset with exact ground truth.

use std::path::PathBuf;

use georay::sim::{generate, PlotsPlatform, SceneKind, SimConfig};

/// `--scene`: the simulator's worlds plus the KITTI-style sequence.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum SceneArg {
    /// Road corridor driven by a wheel-based MMS.
    Corridor,
    /// Agricultural plots flown by a UAV (or driven by a tractor).
    Plots,
    /// A curved road with a work zone, for lane QC.
    Lanes,
    /// A KITTI-style LiDAR + IMU sequence along a path (KITTI 00 excerpt or the corridor) with
    /// per-point times and exact truth, for odometry (see the sequence flags).
    Sequence,
}

/// Arguments of `georay sim`.
#[derive(clap::Args)]
pub struct Args {
    /// World to build (lanes: curved road with a work zone for `georay lanes`; sequence: a
    /// KITTI-style odometry sequence).
    #[arg(long, value_enum, default_value = "corridor")]
    scene: SceneArg,
    /// Platform over the plots (the corridor is driven by the MMS car).
    #[arg(long, value_enum, default_value = "uav")]
    platform: PlotsPlatform,
    /// Corridor, field or drive length, metres [default: 120; 1000 for --scene sequence].
    #[arg(long)]
    length_m: Option<f64>,
    /// Output folder (created); files of the same names in it are replaced.
    #[arg(long)]
    out: PathBuf,
    /// Seed of the layout and of every noise source.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Camera image width and height, pixels.
    #[arg(long, num_args = 2, default_values_t = [640, 400])]
    image_size_px: Vec<u32>,
    /// Add an HDL-32E beside the VLP-16 (corridor).
    #[arg(long)]
    two_lidars: bool,
    /// LiDAR range noise, 1 sigma, metres.
    #[arg(long, default_value_t = 0.0)]
    lidar_noise_m: f64,
    /// GNSS/INS position error random walk, m/sqrt(s).
    #[arg(long, default_value_t = 0.0)]
    gnss_walk_m: f64,
    /// Boresight error (yaw) put into the delivered calibration of the first camera, degrees.
    #[arg(long, default_value_t = 0.0)]
    boresight_error_deg: f64,
    /// Per-image exposure error, 1 sigma of the log gain (0.2 = about +-20 % brightness between
    /// shots); the true gains go to ground_truth/image_exposure.csv.
    #[arg(long, default_value_t = 0.0)]
    exposure_sigma: f64,
    /// Turn IMU noise off.
    #[arg(long)]
    no_imu_noise: bool,
    /// Also write a per-pixel surface-id image beside each camera image
    /// (ground_truth/surface_ids/<camera>/<image>.png, 16-bit scene object ids, 65535 = sky), the
    /// exact truth of which surface each pixel shows (colorization quality benchmark).
    #[arg(long)]
    surface_ids: bool,
    /// Do not write the KITTI-format scan sequence.
    #[arg(long)]
    no_kitti: bool,
    /// Days after planting (plots): one value, or with --dates the comma-separated list of the
    /// survey dates (increasing).
    /// [default: 30]
    #[arg(long, value_delimiter = ',')]
    days_after_planting: Option<Vec<f64>>,
    /// Plots: survey the trial on this many dates with both platforms (UAV and tractor), each date
    /// and platform its own dataset and project.toml under OUT/<date>_<platform>/, plus
    /// OUT/layout.geojson (the plot polygons, WGS84) and OUT/truth/ (plots and plant rows per
    /// date). Without --days-after-planting the dates are 16, 30, 44... days after planting.
    #[arg(long)]
    dates: Option<usize>,
    /// Print a JSON summary.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    sequence: crate::cmd_sim_sequence::SequenceArgs,
}

impl Args {
    fn scene_kind(&self) -> SceneKind {
        match self.scene {
            SceneArg::Plots => SceneKind::Plots,
            SceneArg::Lanes => SceneKind::Lanes,
            SceneArg::Corridor | SceneArg::Sequence => SceneKind::Corridor,
        }
    }

    fn length_m(&self) -> f64 {
        self.length_m.unwrap_or(if self.scene == SceneArg::Sequence { 1000.0 } else { 120.0 })
    }

    fn config(&self) -> anyhow::Result<SimConfig> {
        let length_m = self.length_m();
        anyhow::ensure!(length_m.is_finite() && length_m >= 20.0, "--length-m must be at least 20 m");
        anyhow::ensure!(
            self.exposure_sigma.is_finite() && (0.0..=2.0).contains(&self.exposure_sigma),
            "--exposure-sigma must be 0..2"
        );
        anyhow::ensure!(
            self.image_size_px.iter().all(|&s| (16..=8192).contains(&s)),
            "--image-size-px must be 16..8192"
        );
        Ok(SimConfig {
            scene: self.scene_kind(),
            length_m,
            seed: self.seed,
            image_size_px: [self.image_size_px[0], self.image_size_px[1]],
            two_lidars: self.two_lidars,
            lidar_range_sigma_m: self.lidar_noise_m,
            gnss_position_walk_m_per_sqrt_s: self.gnss_walk_m,
            camera_boresight_error_deg: self.boresight_error_deg,
            image_exposure_sigma: self.exposure_sigma,
            imu_noise: !self.no_imu_noise,
            kitti_sequence: !self.no_kitti,
            surface_ids: self.surface_ids,
            days_after_planting: self.days_after_planting.as_ref().and_then(|d| d.first().copied()).unwrap_or(30.0),
            plots_platform: self.platform,
            ..SimConfig::default()
        })
    }
}

/// The survey dates of a plot series (days after planting), or None for a single dataset.
fn series_days(args: &Args) -> anyhow::Result<Option<Vec<f64>>> {
    let usage = |message: String| anyhow::Error::new(crate::exit_code::Exit { code: crate::exit_code::USAGE, message });
    let Some(n) = args.dates else { return Ok(None) };
    if args.scene != SceneArg::Plots {
        return Err(usage("--dates needs --scene plots".into()));
    }
    if !(1..=20).contains(&n) {
        return Err(usage(format!("--dates must be 1..20, got {n}")));
    }
    let Some(days) = &args.days_after_planting else {
        return Ok(Some(georay::sim::plots_series::default_days_after_planting(n)));
    };
    if days.len() != n {
        return Err(usage(format!("--dates {n} but --days-after-planting lists {} values", days.len())));
    }
    Ok(Some(days.clone()))
}

fn run_series(args: &Args, cfg: &SimConfig, days: &[f64]) -> anyhow::Result<()> {
    let bar = crate::progress::spinner(!args.json);
    let summary = georay::sim::plots_series::generate_plot_series(cfg, days, &args.out, &mut |msg| {
        bar.set_message(msg.to_string())
    })?;
    bar.finish_and_clear();
    if args.json {
        return crate::emit(&serde_json::to_string_pretty(&summary)?);
    }
    crate::emit(&format!("wrote {} datasets to {}", summary.datasets.len(), summary.out_dir.display()))?;
    for d in &summary.datasets {
        crate::emit(&format!(
            "  {} {:>7}  {:>3} days  {} LiDAR points, {} images: {}",
            d.date,
            d.platform,
            d.days_after_planting,
            d.lidar_points,
            d.images,
            d.project.display()
        ))?;
    }
    crate::emit(&format!("layout: {}", summary.layout.display()))
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let cfg = args.config()?;
    if args.scene == SceneArg::Sequence {
        let noise = args.lidar_noise_m;
        return crate::cmd_sim_sequence::run(
            &args.sequence,
            &args.out,
            cfg.length_m,
            args.seed,
            noise,
            !args.no_imu_noise,
            args.json,
        );
    }
    georay::io::check_output_dir(&args.out)?;
    if let Some(days) = series_days(&args)? {
        return run_series(&args, &cfg, &days);
    }
    if let Some(days) = args.days_after_planting.as_ref().filter(|d| d.len() > 1) {
        let message = format!("--days-after-planting lists {} dates: add --dates {}", days.len(), days.len());
        return Err(anyhow::Error::new(crate::exit_code::Exit { code: crate::exit_code::USAGE, message }));
    }
    let bar = crate::progress::spinner(!args.json);
    let summary = generate(&cfg, &args.out, &mut |msg| bar.set_message(msg.to_string()))?;
    bar.finish_and_clear();
    if args.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        println!(
            "wrote {} LiDAR points, {} images, {} KITTI scans ({:.1} s of drive) to {}\nproject: {}",
            summary.lidar_points,
            summary.images,
            summary.kitti_scans,
            summary.duration_s,
            summary.out_dir.display(),
            summary.project.display()
        );
    }
    Ok(())
}
