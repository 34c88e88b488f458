//! The report's odometry section (`georay report --odometry DIR`): a `georay odometry` output folder
//! read back (scans.jsonl and trajectory.tum): scans per status and prediction source, the reasons
//! scans were rejected or skipped, registration fitness and inlier RMSE, and three charts (the path
//! seen from above, fitness and RMSE per scan, step per scan).

use std::path::{Path, PathBuf};

use serde::Serialize;
use serde_json::Value;

use super::chart::{LineChart, Series, PALETTE};
use super::draw::save_png;
use super::report_figure::Figure;
use crate::trajectory::{read_trajectory, ReadOptions, TrajectoryFormat};
use crate::{Error, Result};

/// Rejected / skipped scans listed with their reason (all are counted).
pub const REASONS_LISTED: usize = 20;

/// A rejected or skipped scan.
#[derive(Debug, Clone, Serialize)]
pub struct ScanNote {
    pub scan: u64,
    pub status: String,
    pub reason: String,
}

/// The section.
#[derive(Debug, Clone, Serialize)]
pub struct OdometrySection {
    pub dir: PathBuf,
    pub scans: usize,
    /// First scan included.
    pub accepted: usize,
    pub rejected: usize,
    pub skipped: usize,
    pub deskewed: usize,
    pub predicted_by_imu: usize,
    pub predicted_by_constant_velocity: usize,
    pub degenerate: usize,
    pub not_converged: usize,
    pub path_length_m: f64,
    pub median_fitness: Option<f64>,
    pub min_fitness: Option<f64>,
    pub median_inlier_rmse_m: Option<f64>,
    pub max_inlier_rmse_m: Option<f64>,
    pub notes: Vec<ScanNote>,
    pub figures: Vec<Figure>,
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    v.sort_by(f64::total_cmp);
    v.get(v.len().saturating_sub(1) / 2).copied()
}

/// Read `dir` (a `georay odometry` output) and draw its charts under `out/figures/`.
pub fn odometry_section(dir: &Path, out: &Path) -> Result<OdometrySection> {
    let log = dir.join("scans.jsonl");
    let text = std::fs::read_to_string(&log).map_err(|e| Error::io(&log, e))?;
    let mut records = Vec::new();
    for (i, line) in text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let v: Value = serde_json::from_str(line)
            .map_err(|e| Error::format(&log, Some(i as u64 + 1), format!("line {}: {e}", i + 1)))?;
        if !v["status"].is_string() || !v["scan"].is_u64() {
            return Err(Error::format(&log, Some(i as u64 + 1), "not a `georay odometry` scan record"));
        }
        records.push(v);
    }
    if records.is_empty() {
        return Err(Error::format(&log, None, "no scan record: not a `georay odometry` output"));
    }
    let tum = dir.join("trajectory.tum");
    let trajectory = read_trajectory(&tum, TrajectoryFormat::Tum, &ReadOptions::default())?;
    let status = |s: &str| records.iter().filter(|r| r["status"] == s).count();
    let flag = |f: &str| records.iter().filter(|r| r["registration"][f].as_bool() == Some(true)).count();
    let fitness: Vec<f64> = records.iter().filter_map(|r| r["registration"]["fitness"].as_f64()).collect();
    let rmse: Vec<f64> = records.iter().filter_map(|r| r["registration"]["inlier_rmse_m"].as_f64()).collect();
    let positions: Vec<[f64; 2]> = trajectory.poses().iter().map(|p| [p.translation.x, p.translation.y]).collect();
    let path_length_m: f64 = positions.windows(2).map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1])).sum();
    let notes = records
        .iter()
        .filter(|r| r["status"] == "rejected" || r["status"] == "skipped")
        .take(REASONS_LISTED)
        .map(|r| ScanNote {
            scan: r["scan"].as_u64().unwrap_or(0),
            status: r["status"].as_str().unwrap_or("").into(),
            reason: r["reason"].as_str().unwrap_or("").into(),
        })
        .collect();
    let mut section = OdometrySection {
        dir: dir.to_path_buf(),
        scans: records.len(),
        accepted: status("accepted") + status("first"),
        rejected: status("rejected"),
        skipped: status("skipped"),
        deskewed: records.iter().filter(|r| r["deskewed"].as_bool() == Some(true)).count(),
        predicted_by_imu: records.iter().filter(|r| r["prediction"] == "imu").count(),
        predicted_by_constant_velocity: records.iter().filter(|r| r["prediction"] == "constant_velocity").count(),
        degenerate: flag("degenerate"),
        not_converged: records.iter().filter(|r| r["registration"]["converged"].as_bool() == Some(false)).count(),
        path_length_m,
        median_fitness: median(fitness.clone()),
        min_fitness: fitness.iter().copied().reduce(f64::min),
        median_inlier_rmse_m: median(rmse.clone()),
        max_inlier_rmse_m: rmse.iter().copied().reduce(f64::max),
        notes,
        figures: Vec::new(),
    };
    section.figures = charts(&records, positions, &section, out)?;
    Ok(section)
}

fn charts(records: &[Value], positions: Vec<[f64; 2]>, s: &OdometrySection, out: &Path) -> Result<Vec<Figure>> {
    let per_scan = |field: &str, sub: Option<&str>| -> Vec<[f64; 2]> {
        records
            .iter()
            .filter_map(|r| {
                let v = match sub {
                    Some(sub) => r[field][sub].as_f64(),
                    None => r[field].as_f64(),
                }?;
                Some([r["scan"].as_u64()? as f64, v])
            })
            .collect()
    };
    let series = |label: &str, k: usize, points| Series { label: label.into(), color: PALETTE[k], points };
    let chart = |title: &str, x: &str, y: &str, series, equal_aspect| LineChart {
        title: title.into(),
        x_label: x.into(),
        y_label: y.into(),
        series,
        equal_aspect,
        width_px: 1000,
        height_px: if equal_aspect { 600 } else { 360 },
    };
    let drawn = [
        (
            "odometry_path",
            chart("Odometry path (top view)", "x, m", "y, m", vec![series("trajectory", 0, positions)], true),
            format!(
                "Odometry path seen from above: {} scans over {:.1} m; {} accepted, {} rejected, {} skipped.",
                s.scans, s.path_length_m, s.accepted, s.rejected, s.skipped
            ),
        ),
        (
            "odometry_fitness",
            chart(
                "Registration per scan",
                "scan",
                "fitness / inlier RMSE, m",
                vec![
                    series("fitness", 1, per_scan("registration", Some("fitness"))),
                    series("inlier RMSE, m", 2, per_scan("registration", Some("inlier_rmse_m"))),
                ],
                false,
            ),
            format!(
                "Fitness (median {}, min {}) and inlier RMSE (median {}, max {}) of every registered scan; {} \
                 degenerate, {} not converged.",
                fmt(s.median_fitness, 3, ""),
                fmt(s.min_fitness, 3, ""),
                fmt(s.median_inlier_rmse_m, 3, " m"),
                fmt(s.max_inlier_rmse_m, 3, " m"),
                s.degenerate,
                s.not_converged
            ),
        ),
        (
            "odometry_steps",
            chart(
                "Motion per scan",
                "scan",
                "step, m / yaw, deg",
                vec![series("step, m", 0, per_scan("step_m", None)), series("yaw, deg", 4, per_scan("step_yaw_deg", None))],
                false,
            ),
            format!(
                "Step length and yaw between consecutive scans; {} scans predicted by the IMU, {} by constant velocity.",
                s.predicted_by_imu, s.predicted_by_constant_velocity
            ),
        ),
    ];
    let mut figures = Vec::new();
    for (name, chart, caption) in drawn {
        let file = format!("figures/{name}.png");
        let image = chart.draw()?;
        save_png(&out.join(&file), &image)?;
        figures.push(Figure::new(&file, caption, &image));
    }
    Ok(figures)
}

fn fmt(v: Option<f64>, decimals: usize, unit: &str) -> String {
    v.map_or("-".into(), |v| format!("{v:.decimals$}{unit}"))
}
