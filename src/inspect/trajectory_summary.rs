//! `inspect` summaries of trajectory, KITTI calib and project files: counts, time span, rates,
//! bounds and path length.

use std::collections::BTreeMap;
use std::path::Path;

use serde_json::{json, Value};

use super::summary::Summary;
use crate::project::{KittiCalib, Project};
use crate::trajectory::sbet::{read_sbet, sbet_to_trajectory, SbetOptions, SbetRecord};
use crate::trajectory::{
    detect_trajectory_format, read_trajectory, unrecognised_trajectory, ReadOptions, Trajectory, TrajectoryFormat,
};
use crate::{Error, Result};

/// Summarise a trajectory (SBET, TUM, KITTI, EuRoC, CSV), a KITTI calib file or a project TOML,
/// detected from the extension and content. Other files are [`Error::Unsupported`].
pub fn summarize_trajectory(path: &Path) -> Result<Summary> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    if ext == "toml" {
        return summarize_project(path);
    }
    if ext == "txt" && is_kitti_calib(path)? {
        return summarize_calib(path);
    }
    let format = detect_trajectory_format(path)?.ok_or_else(|| unrecognised_trajectory(path))?;
    let mut facts = BTreeMap::new();
    let (name, trajectory) = match format {
        TrajectoryFormat::Sbet => {
            let records = read_sbet(path)?;
            let trajectory = sbet_to_trajectory(path, &records, &SbetOptions::default())?;
            let deg = |f: fn(&SbetRecord) -> f64| {
                let v: Vec<f64> = records.iter().map(f).collect();
                json!([
                    v.iter().copied().fold(f64::INFINITY, f64::min),
                    v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
                ])
            };
            facts.insert("latitude_deg_range".into(), deg(|r| r.latitude_rad.to_degrees()));
            facts.insert("longitude_deg_range".into(), deg(|r| r.longitude_rad.to_degrees()));
            facts.insert("altitude_m_range".into(), deg(|r| r.altitude_m));
            facts.insert("frame".into(), json!("local ENU about the first record"));
            facts.insert("time_base".into(), json!("GPS seconds of week"));
            ("Applanix SBET", trajectory)
        }
        TrajectoryFormat::Kitti => {
            let times = kitti_times_beside(path);
            let options = ReadOptions { kitti_times_path: times.clone(), ..Default::default() };
            let trajectory = read_trajectory(path, format, &options)?;
            let times_fact =
                times.map(|t| t.display().to_string()).unwrap_or_else(|| "none (frame index as seconds)".into());
            facts.insert("times_file".into(), json!(times_fact));
            ("KITTI poses (world_from_camera0)", trajectory)
        }
        TrajectoryFormat::Tum => ("TUM trajectory", read_trajectory(path, format, &ReadOptions::default())?),
        TrajectoryFormat::Euroc => ("EuRoC ground-truth CSV", read_trajectory(path, format, &ReadOptions::default())?),
        TrajectoryFormat::Csv => ("georay trajectory CSV", read_trajectory(path, format, &ReadOptions::default())?),
    };
    trajectory_facts(&trajectory, &mut facts);
    Ok(Summary { path: path.to_path_buf(), format: name.to_string(), facts })
}

/// A KITTI `times.txt` for a pose file: `<stem>_times.txt` or `times.txt` beside it.
fn kitti_times_beside(path: &Path) -> Option<std::path::PathBuf> {
    let stem = path.file_stem()?.to_str()?;
    let dir = path.parent()?;
    [dir.join(format!("{stem}_times.txt")), dir.join("times.txt")].into_iter().find(|p| p.is_file())
}

/// A `*calib*.txt` file, or one with a line starting with a KITTI calib key.
fn is_kitti_calib(path: &Path) -> Result<bool> {
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("").to_ascii_lowercase();
    if name.contains("calib") {
        return Ok(true);
    }
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    const KEYS: [&[u8]; 8] =
        [b"P0:", b"P1:", b"P2:", b"P3:", b"P_rect", b"calib_time:", b"R0_rect:", b"Tr_velo_to_cam:"];
    Ok(bytes.split(|&b| b == b'\n').any(|line| KEYS.iter().any(|k| line.trim_ascii_start().starts_with(k))))
}

/// Pose count, time span, rates, bounds and path length of a trajectory.
pub(crate) fn trajectory_facts(trajectory: &Trajectory, facts: &mut BTreeMap<String, Value>) {
    let times = trajectory.times_s();
    facts.insert("poses".into(), json!(trajectory.len()));
    if let Some((start, end)) = trajectory.span_s() {
        facts.insert("time_start_s".into(), json!(start));
        facts.insert("time_end_s".into(), json!(end));
        facts.insert("duration_s".into(), json!(end - start));
    }
    let mut steps: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    if !steps.is_empty() {
        steps.sort_by(f64::total_cmp);
        let median = steps[steps.len() / 2];
        facts.insert("rate_hz_median".into(), json!(1.0 / median));
        facts.insert("time_step_s_min".into(), json!(steps[0]));
        facts.insert("time_step_s_max".into(), json!(steps[steps.len() - 1]));
    }
    let positions: Vec<glam::DVec3> = trajectory.poses().iter().map(|p| p.translation).collect();
    if let Some(first) = positions.first() {
        let (lo, hi) = positions.iter().fold((*first, *first), |(lo, hi), p| (lo.min(*p), hi.max(*p)));
        facts.insert("bounds_min_m".into(), json!(lo.to_array()));
        facts.insert("bounds_max_m".into(), json!(hi.to_array()));
    }
    let length_m: f64 = positions.windows(2).map(|w| (w[1] - w[0]).length()).sum();
    facts.insert("path_length_m".into(), json!(length_m));
    if let Some((start, end)) = trajectory.span_s().filter(|(s, e)| e > s) {
        facts.insert("mean_speed_mps".into(), json!(length_m / (end - start)));
    }
}

fn summarize_calib(path: &Path) -> Result<Summary> {
    let calib = KittiCalib::read(path)?;
    let mut facts = BTreeMap::new();
    let k = calib.intrinsics(2);
    facts.insert("kind".into(), json!(format!("{:?}", calib.kind)));
    facts.insert("p2_intrinsics_px".into(), json!({"fx": k.fx_px, "fy": k.fy_px, "cx": k.cx_px, "cy": k.cy_px}));
    facts.insert("camera2_offset_m".into(), json!(calib.camera_offset_m(2).to_array()));
    let t = calib.camera_from_velodyne();
    facts.insert("camera_from_velodyne_translation_m".into(), json!(t.translation.to_array()));
    facts.insert("has_imu_to_velodyne".into(), json!(calib.velodyne_from_imu.is_some()));
    Ok(Summary { path: path.to_path_buf(), format: "KITTI calibration".into(), facts })
}

fn summarize_project(path: &Path) -> Result<Summary> {
    let project = Project::load(path)?;
    let mut facts = BTreeMap::new();
    facts.insert("datasets".into(), json!(project.datasets.iter().map(|d| d.name.clone()).collect::<Vec<_>>()));
    facts.insert(
        "trajectory".into(),
        json!({
            "path": project.trajectory.path.display().to_string(),
            "format": project.trajectory.format.name(),
        }),
    );
    let lidars: Vec<Value> =
        project.lidars.iter().map(|l| json!({"name": l.name, "files": l.paths.len(), "format": l.format})).collect();
    facts.insert("lidars".into(), json!(lidars));
    let cameras: Vec<Value> = project
        .cameras
        .iter()
        .map(|c| json!({"name": c.name, "model": c.model.model, "width": c.model.width, "height": c.model.height}))
        .collect();
    facts.insert("cameras".into(), json!(cameras));
    Ok(Summary { path: path.to_path_buf(), format: "georay project".into(), facts })
}
