//! The report's dataset summary (sensors, time span, points, images, trajectory length) and
//! trajectory quality (sampling gaps, speed and attitude over time) of one project.

use std::path::{Path, PathBuf};

use glam::DQuat;
use serde::Serialize;

use super::chart::{LineChart, Series, PALETTE};
use super::draw::save_png;
use super::report_figure::Figure;
use crate::fusion::image_catalog::ImageCatalog;
use crate::geometry::{enu_from_ned, roll_pitch_heading_rad_from_quat};
use crate::io::open_point_cloud;
use crate::project::Project;
use crate::trajectory::Trajectory;
use crate::Result;

/// A pose interval longer than this many times the median interval is a gap.
pub const GAP_FACTOR: f64 = 5.0;
/// Speed is measured over poses at least this far apart in time, seconds (raw 200 Hz differences
/// are noise).
pub const SPEED_WINDOW_S: f64 = 0.1;
/// Gaps listed individually (all are counted).
const GAPS_LISTED: usize = 20;

/// One camera of the project.
#[derive(Debug, Clone, Serialize)]
pub struct CameraInfo {
    pub name: String,
    /// `pinhole`, `fisheye` or `equirectangular`.
    pub model: String,
    pub width_px: u32,
    pub height_px: u32,
    /// Images in its timestamp file.
    pub images: usize,
}

/// One LiDAR of the project.
#[derive(Debug, Clone, Serialize)]
pub struct LidarInfo {
    pub name: String,
    pub files: Vec<PathBuf>,
    /// Points in its files (header counts).
    pub points: u64,
}

/// What the project holds.
#[derive(Debug, Clone, Serialize)]
pub struct DatasetSummary {
    pub project: PathBuf,
    pub name: String,
    pub cameras: Vec<CameraInfo>,
    pub lidars: Vec<LidarInfo>,
    /// Trajectory span (trajectory clock), seconds.
    pub time_start_s: f64,
    pub time_end_s: f64,
    pub duration_s: f64,
    /// LiDAR points over all files.
    pub points: u64,
    /// Images over all cameras.
    pub images: usize,
    /// Images whose time is outside the trajectory (not posed).
    pub images_outside_trajectory: usize,
    /// Path length of the trajectory, metres.
    pub trajectory_length_m: f64,
}

/// A stretch without poses.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Gap {
    pub start_s: f64,
    pub duration_s: f64,
}

/// Sampling and motion of the trajectory.
#[derive(Debug, Clone, Serialize)]
pub struct TrajectoryQuality {
    pub poses: usize,
    /// Median pose interval, seconds, and the rate it implies, Hz.
    pub median_interval_s: f64,
    pub rate_hz: f64,
    /// Intervals longer than `GAP_FACTOR` times the median count as gaps.
    pub gap_threshold_s: f64,
    pub gaps: usize,
    pub largest_gap_s: f64,
    /// The first gaps (at most 20).
    pub gap_list: Vec<Gap>,
    pub mean_speed_mps: f64,
    pub max_speed_mps: f64,
    /// Roll, pitch and heading ranges (east-north-up mapping frame, forward-right-down body), degrees.
    pub roll_range_deg: [f64; 2],
    pub pitch_range_deg: [f64; 2],
    pub heading_range_deg: [f64; 2],
}

fn camera_model_name(project: &Project, i: usize) -> String {
    format!("{:?}", project.cameras[i].model.model).to_lowercase()
}

/// The summary of `project` (trajectory and catalogue already read).
pub fn dataset_summary(
    path: &Path,
    project: &Project,
    trajectory: &Trajectory,
    catalog: &ImageCatalog,
) -> Result<DatasetSummary> {
    let mut lidars = Vec::new();
    for l in &project.lidars {
        let mut points = 0;
        for p in &l.paths {
            points += open_point_cloud(p)?.point_count();
        }
        lidars.push(LidarInfo { name: l.name.clone(), files: l.paths.clone(), points });
    }
    let cameras: Vec<CameraInfo> = (0..project.cameras.len())
        .map(|i| CameraInfo {
            name: project.cameras[i].name.clone(),
            model: camera_model_name(project, i),
            width_px: project.cameras[i].model.width,
            height_px: project.cameras[i].model.height,
            images: catalog.images.iter().filter(|im| im.camera_index == i).count(),
        })
        .collect();
    let times = trajectory.times_s();
    let poses = trajectory.poses();
    let length: f64 = poses.windows(2).map(|w| (w[1].translation - w[0].translation).length()).sum();
    let (t0, t1) = (times.first().copied().unwrap_or(0.0), times.last().copied().unwrap_or(0.0));
    Ok(DatasetSummary {
        project: path.to_path_buf(),
        name: project.datasets.first().map_or_else(|| path.display().to_string(), |d| d.name.clone()),
        points: lidars.iter().map(|l| l.points).sum(),
        images: cameras.iter().map(|c| c.images).sum::<usize>() + catalog.images_outside_trajectory,
        images_outside_trajectory: catalog.images_outside_trajectory,
        cameras,
        lidars,
        time_start_s: t0,
        time_end_s: t1,
        duration_s: t1 - t0,
        trajectory_length_m: length,
    })
}

fn range_deg(values: &[f64]) -> [f64; 2] {
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if lo.is_finite() {
        [lo, hi]
    } else {
        [0.0, 0.0]
    }
}

/// Trajectory quality plus its two charts (speed, attitude over time) written into `dir`.
pub fn trajectory_quality(trajectory: &Trajectory, dir: &Path, stem: &str) -> Result<(TrajectoryQuality, Vec<Figure>)> {
    let times = trajectory.times_s();
    let poses = trajectory.poses();
    let mut intervals: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    let gaps_all: Vec<Gap> = times.windows(2).map(|w| Gap { start_s: w[0], duration_s: w[1] - w[0] }).collect();
    intervals.sort_by(f64::total_cmp);
    let median = intervals.get(intervals.len() / 2).copied().unwrap_or(0.0);
    let threshold = GAP_FACTOR * median;
    let gaps: Vec<Gap> = gaps_all.into_iter().filter(|g| g.duration_s > threshold).collect();
    let t0 = times.first().copied().unwrap_or(0.0);
    // Speed over windows of SPEED_WINDOW_S (pose k to the first pose at least that much later).
    let (mut speed, mut j) = (Vec::new(), 0usize);
    for i in 0..times.len() {
        j = j.max(i + 1);
        while j < times.len() && times[j] - times[i] < SPEED_WINDOW_S {
            j += 1;
        }
        if j >= times.len() {
            break;
        }
        let v = (poses[j].translation - poses[i].translation).length() / (times[j] - times[i]);
        speed.push([0.5 * (times[i] + times[j]) - t0, v]);
    }
    let ned_from_enu = DQuat::from_mat3(&enu_from_ned().transpose());
    let (mut roll, mut pitch, mut heading) = (Vec::new(), Vec::new(), Vec::new());
    for (t, p) in times.iter().zip(poses) {
        let (r, pi, h) = roll_pitch_heading_rad_from_quat(ned_from_enu * p.rotation);
        roll.push([t - t0, r.to_degrees()]);
        pitch.push([t - t0, pi.to_degrees()]);
        heading.push([t - t0, h.to_degrees()]);
    }
    let second = |v: &[[f64; 2]]| v.iter().map(|p| p[1]).collect::<Vec<_>>();
    let speeds = second(&speed);
    let quality = TrajectoryQuality {
        poses: times.len(),
        median_interval_s: median,
        rate_hz: if median > 0.0 { 1.0 / median } else { 0.0 },
        gap_threshold_s: threshold,
        gaps: gaps.len(),
        largest_gap_s: gaps.iter().map(|g| g.duration_s).fold(0.0, f64::max),
        gap_list: gaps.iter().take(GAPS_LISTED).copied().collect(),
        mean_speed_mps: if speeds.is_empty() { 0.0 } else { speeds.iter().sum::<f64>() / speeds.len() as f64 },
        max_speed_mps: speeds.iter().copied().fold(0.0, f64::max),
        roll_range_deg: range_deg(&second(&roll)),
        pitch_range_deg: range_deg(&second(&pitch)),
        heading_range_deg: range_deg(&second(&heading)),
    };
    let chart = |title: String, y: &str, series: Vec<Series>| LineChart {
        title,
        x_label: "time since the first pose, s".into(),
        y_label: y.into(),
        series,
        equal_aspect: false,
        width_px: 1000,
        height_px: 360,
    };
    let s = |label: &str, k: usize, points: Vec<[f64; 2]>| Series { label: label.into(), color: PALETTE[k], points };
    let speed_chart = chart(
        format!(
            "Speed over {SPEED_WINDOW_S} s windows: mean {:.2} m/s, max {:.2} m/s",
            quality.mean_speed_mps, quality.max_speed_mps
        ),
        "speed, m/s",
        vec![s("speed", 0, speed)],
    );
    let attitude_chart = chart(
        "Attitude over time".into(),
        "angle, deg",
        vec![s("roll", 0, roll), s("pitch", 1, pitch), s("heading", 2, heading)],
    );
    let mut figures = Vec::new();
    let speed_caption = format!(
        "Speed over time ({} poses at {:.1} Hz median; {} gaps longer than {:.3} s, largest {:.3} s): mean {:.2} m/s, max {:.2} m/s.",
        quality.poses, quality.rate_hz, quality.gaps, quality.gap_threshold_s, quality.largest_gap_s, quality.mean_speed_mps, quality.max_speed_mps
    );
    let [r0, r1] = quality.roll_range_deg;
    let [p0, p1] = quality.pitch_range_deg;
    let [h0, h1] = quality.heading_range_deg;
    let attitude_caption = format!(
        "Attitude over time: roll {r0:.2} to {r1:.2} deg, pitch {p0:.2} to {p1:.2} deg, heading {h0:.2} to {h1:.2} deg."
    );
    for (name, c, caption) in [("speed", speed_chart, speed_caption), ("attitude", attitude_chart, attitude_caption)] {
        let image = c.draw()?;
        let file = format!("figures/{stem}_{name}.png");
        save_png(&dir.join(&file), &image)?;
        figures.push(Figure::new(&file, caption, &image));
    }
    Ok((quality, figures))
}
